#version 460
#define FRAME_IN_PRIVATE_MEMORY
// Segment voxelization: every segment walks every voxel it crosses (an exact 3D DDA in
// fixed point) and adds to each the length it runs inside it (between the faces it enters
// and leaves by), times its opacity weight; so the volume holds the strands' length per voxel
// whatever the segment length or the grid. An invocation walks SCATTER_SEGMENTS consecutive
// segments (a strand's, mostly), merging its visits to a voxel.
layout(local_size_x = 64) in;
#include "common/frame.glsl"
#include "volume/voxel.glsl"

// Walk the segment a→b of opacity weight `weight` into `run`.
void walk_segment(vec3 a, vec3 b, float weight, inout ScatterRun run) {
    vec3 t = normalize(b - a + vec3(0.0, 1e-20, 0.0));
    float length_voxels = length(b - a) / frame.volume_origin.w * weight;
    ivec3 p0 = to_fixed(a);
    ivec3 p1 = to_fixed(b);
    ivec3 v = p0 / VOXEL_FIXED_ONE;
    ivec3 last = p1 / VOXEL_FIXED_ONE;
    ivec3 d = p1 - p0;
    ivec3 step_dir = ivec3(sign(d));
    ivec3 den = abs(d);
    // Fixed-point distance along each axis to the next voxel face in the walk direction.
    ivec3 num;
    for (int i = 0; i < 3; ++i) {
        int face = step_dir[i] > 0 ? (v[i] + 1) * VOXEL_FIXED_ONE : v[i] * VOXEL_FIXED_ONE;
        num[i] = abs(face - p0[i]);
    }
    int remaining = abs(last.x - v.x) + abs(last.y - v.y) + abs(last.z - v.z);
    // The fraction of the segment walked so far (the last face crossed).
    float walked = 0.0;
    for (int n = 0; n < remaining; ++n) {
        // The axis whose face comes first: compare num_i / den_i without dividing.
        int axis = -1;
        for (int i = 0; i < 3; ++i) {
            if (den[i] == 0 || v[i] == last[i]) continue;
            if (axis < 0 || num[i] * den[axis] < num[axis] * den[i]) axis = i;
        }
        if (axis < 0) break;
        float crossing = clamp(float(num[axis]) / float(den[axis]), walked, 1.0);
        add_to_voxel(v, (crossing - walked) * length_voxels, t, run);
        walked = crossing;
        v[axis] += step_dir[axis];
        num[axis] += VOXEL_FIXED_ONE;
    }
    add_to_voxel(v, (1.0 - walked) * length_voxels, t, run);
}

void main() {
    LOAD_FRAME
    uvec2 range = scatter_range();
    ScatterRun run = empty_run();
    SegmentCursor cursor = no_segment();
    for (uint segment = range.x; segment < range.y; ++segment) {
        vec3 a, b;
        float weight;
        load_segment(segment, cursor, a, b, weight);
        walk_segment(a, b, weight, run);
    }
    flush_run(run);
}
