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
    SegmentCursor cursor = no_segment();
    for (uint segment = range.x; segment < range.y; ++segment) {
        vec3 a, b;
        float weight;
        load_segment(segment, cursor, a, b, weight);
        vec3 t = normalize(b - a + vec3(0.0, 1e-20, 0.0));
        float half_length = 0.5 * length(b - a) / frame.volume_origin.w * weight;
        add_to_voxel(to_fixed(a) / VOXEL_FIXED_ONE, half_length, t, run);
        add_to_voxel(to_fixed(b) / VOXEL_FIXED_ONE, half_length, t, run);
    }
    flush_run(run);
}
