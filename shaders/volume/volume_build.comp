#version 460
// Turn the atomic sums into sampled volumes: the weighted strand length per voxel (the
// density D, in voxels of length), the tangent second moments normalised per cell (trace 1;
// isotropic where a cell is empty), and a coarse occupancy grid dilated by one voxel, so that
// skipping empty cells never skips a sample that trilinear filtering would see as non-zero.
// Only the bricks the scatter touched: the rest were cleared (density 0, isotropic moments).
// Each workgroup is one brick at a time, walking the list with a stride of the group count.
#include "common/frame.glsl"
#include "volume/bricks.glsl"
layout(local_size_x = OCCUPANCY_CELL, local_size_y = OCCUPANCY_CELL, local_size_z = OCCUPANCY_CELL) in;

layout(set = 0, binding = BINDING_VOXEL_LENGTH, r32ui) uniform readonly uimage3D voxel_length;
layout(set = 0, binding = BINDING_VOXEL_MOMENTS, r32i) uniform readonly iimage3D voxel_moments;
layout(set = 0, binding = BINDING_DENSITY_OUT, r16f) uniform writeonly image3D density_out;
layout(set = 0, binding = BINDING_MOMENTS_A_OUT, rgba16f) uniform writeonly image3D moments_a_out;
layout(set = 0, binding = BINDING_MOMENTS_B_OUT, rgba16f) uniform writeonly image3D moments_b_out;
layout(set = 0, binding = BINDING_OCCUPANCY_OUT, r32ui) uniform writeonly uimage3D occupancy;

void build_voxel(ivec3 v, uvec3 size) {
    uint units = imageLoad(voxel_length, v).r;
    imageStore(density_out, v, vec4(float(units) / float(LENGTH_FIXED_ONE)));
    if (units > 0u) {
        int cell = int(frame.volume_size.w);
        ivec3 cells = (ivec3(size) + cell - 1) / cell;
        for (int i = 0; i < 8; ++i) {
            ivec3 corner = v + ivec3(i & 1, (i >> 1) & 1, (i >> 2) & 1) * 2 - 1;
            imageStore(occupancy, clamp(corner / cell, ivec3(0), cells - 1), uvec4(1u));
        }
    }
    // One invocation per half-resolution cell writes its moments.
    if (all(equal(v % 2, ivec3(0)))) {
        ivec3 c = v / 2;
        float m[6];
        for (int k = 0; k < 6; ++k) {
            m[k] = float(imageLoad(voxel_moments, ivec3(6 * c.x + k, c.yz)).r);
        }
        float trace = m[0] + m[1] + m[2];
        vec4 a = vec4(1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0, 0.0);
        vec4 b = vec4(0.0);
        if (trace > 0.0) {
            a = vec4(m[0], m[1], m[2], m[3]) / trace;
            b = vec4(m[4], m[5], 0.0, 0.0) / trace;
        }
        imageStore(moments_a_out, c, a);
        imageStore(moments_b_out, c, b);
    }
}

void main() {
    uvec3 size = frame.volume_size.xyz;
    for (uint i = gl_WorkGroupID.x; i < bricks.count; i += gl_NumWorkGroups.x) {
        uvec3 v = brick_coords(bricks.data[bricks.cells + i]) * OCCUPANCY_CELL + gl_LocalInvocationID;
        if (all(lessThan(v, size))) build_voxel(ivec3(v), size);
    }
}
