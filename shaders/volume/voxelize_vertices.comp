#version 460
#define FRAME_IN_PRIVATE_MEMORY
// Vertex voxelization (the paper's method): each segment leaves half its length (times its
// weight) in the voxel of each of its two vertices, with its tangent. A strand's length is all
// in the volume, but long segments leave gaps between their vertices' voxels. An invocation
// takes SCATTER_SEGMENTS consecutive segments.
layout(local_size_x = 64) in;
#include "common/frame.glsl"
#include "volume/voxel.glsl"

void main() {
    LOAD_FRAME
    uvec2 range = scatter_range();
    ScatterRun run = empty_run();
    for (uint segment = range.x; segment < range.y; ++segment) {
        uint ia = indices[2u * segment];
        uint ib = indices[2u * segment + 1u];
        vec3 a = positions[ia].xyz;
        vec3 b = positions[ib].xyz;
        vec3 t = normalize(b - a + vec3(0.0, 1e-20, 0.0));
        float half_length = 0.5 * length(b - a) / frame.volume_origin.w * 0.5 * (point_weight(ia) + point_weight(ib));
        add_to_voxel(to_fixed(a) / VOXEL_FIXED_ONE, half_length, t, run);
        add_to_voxel(to_fixed(b) / VOXEL_FIXED_ONE, half_length, t, run);
    }
    flush_run(run);
}
