#version 460
// Vertex voxelization (the paper's method): each vertex adds 1 to its voxel's count and
// its tangent to the voxel's tangent sum. Long segments leave gaps between their vertices.
layout(local_size_x = 64) in;
#include "common/frame.glsl"
#include "volume/voxel.glsl"
#include "common/linear.glsl"

void main() {
    if (gl_LocalInvocationIndex == 0u) group_max = 0u;
    barrier();
    uint vertex = linear_invocation();
    uint local_max = 0u;
    if (vertex < info.elements) {
        ivec3 v = to_fixed(positions[vertex].xyz) / VOXEL_FIXED_ONE;
        add_to_voxel(v, quantize_tangent(tangents[vertex].xyz), local_max);
    }
    atomicMax(group_max, local_max);
    barrier();
    if (gl_LocalInvocationIndex == 0u) atomicMax(info.max_count, group_max);
}
