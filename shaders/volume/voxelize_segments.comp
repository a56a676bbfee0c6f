#version 460
// Segment voxelization: every segment walks every voxel it crosses (an exact 3D DDA in
// fixed point), so long segments leave no gaps; each visit adds 1 to the voxel's count and
// the segment's quantized tangent to the voxel's tangent sum.
layout(local_size_x = 64) in;
#include "common/frame.glsl"
#include "volume/voxel.glsl"
#include "common/linear.glsl"

void main() {
    if (gl_LocalInvocationIndex == 0u) group_max = 0u;
    barrier();
    uint segment = linear_invocation();
    uint local_max = 0u;
    if (segment < info.elements) {
        vec3 a = positions[indices[2u * segment]].xyz;
        vec3 b = positions[indices[2u * segment + 1u]].xyz;
        ivec3 tq = quantize_tangent(normalize(b - a + vec3(0.0, 1e-20, 0.0)));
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
        add_to_voxel(v, tq, local_max);
        for (int n = 0; n < remaining; ++n) {
            // The axis whose face comes first: compare num_i / den_i without dividing.
            int axis = -1;
            for (int i = 0; i < 3; ++i) {
                if (den[i] == 0 || v[i] == last[i]) continue;
                if (axis < 0 || num[i] * den[axis] < num[axis] * den[i]) axis = i;
            }
            if (axis < 0) break;
            v[axis] += step_dir[axis];
            num[axis] += VOXEL_FIXED_ONE;
            add_to_voxel(v, tq, local_max);
        }
    }
    atomicMax(group_max, local_max);
    barrier();
    if (gl_LocalInvocationIndex == 0u) atomicMax(info.max_count, group_max);
}
