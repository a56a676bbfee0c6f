#version 460
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#define FRAME_IN_PRIVATE_MEMORY
// Turn the atomic sums into sampled volumes: the weighted strand length per voxel (the
// density D, in voxels of length), the tangent second moments normalised per cell (trace 1;
// isotropic where a cell is empty), and a coarse occupancy grid dilated by one voxel, so that
// skipping empty cells never skips a sample that trilinear filtering would see as non-zero.
// Only the bricks the scatter touched: the rest were cleared (density 0, isotropic moments).
// Each workgroup is one brick at a time, walking the list with a stride of the group count;
// each invocation one half-resolution cell (2³ voxels and their moments), so no invocation
// idles. The bricks a subgroup's cells dilate into are gathered across it (subgroupOr) and
// stored by one of its lanes. No shared memory and no barrier: lavapipe runs a workgroup that
// has a barrier as coroutines that switch at each one (the bear at 8 radii: 1.5 ms of a
// voxelize pass whose brick list is empty).
#include "common/frame.glsl"
#include "volume/bricks.glsl"
layout(local_size_x = OCCUPANCY_CELL / 2, local_size_y = OCCUPANCY_CELL / 2, local_size_z = OCCUPANCY_CELL / 2) in;

layout(set = 0, binding = BINDING_VOXEL_LENGTH, r32ui) uniform readonly uimage3D voxel_length;
layout(set = 0, binding = BINDING_VOXEL_MOMENTS, r32i) uniform readonly iimage3D voxel_moments;
layout(set = 0, binding = BINDING_DENSITY_OUT, r16f) uniform writeonly image3D density_out;
layout(set = 0, binding = BINDING_MOMENTS_A_OUT, rgba16f) uniform writeonly image3D moments_a_out;
layout(set = 0, binding = BINDING_MOMENTS_B_OUT, rgba16f) uniform writeonly image3D moments_b_out;
layout(set = 0, binding = BINDING_OCCUPANCY_OUT, r32ui) uniform writeonly uimage3D occupancy;

// Per axis, the offsets {-1, 0, +1} (bits 0, 1, 2) of the bricks that hold v - 1 and v + 1.
uvec3 axis_offsets(uvec3 local) {
    uvec3 low = uvec3(equal(local, uvec3(0u)));
    uvec3 high = uvec3(equal(local, uvec3(OCCUPANCY_CELL - 1u)));
    return uvec3(2u) | low | (high << 2u);
}

// The 27-bit set of bricks whose offset lies in the product of the three axes' sets: bit
// (x + 3 y + 9 z) for the brick at offset (x, y, z) - 1 from this one.
uint neighbour_mask(uvec3 s) {
    uint x = 0u, y = 0u, z = 0u;
    for (uint j = 0u; j < 3u; ++j) {
        if ((s.x & (1u << j)) != 0u) x |= 0x1249249u << j;
        if ((s.y & (1u << j)) != 0u) y |= 0x1C0E07u << (3u * j);
        if ((s.z & (1u << j)) != 0u) z |= 0x1FFu << (9u * j);
    }
    return x & y & z;
}

// Density for the voxels of cell c, the moments of c; the bricks its hair dilates into (the
// bricks that hold a voxel within one voxel of a non-empty one).
uint build_cell(uvec3 brick, uvec3 c, uvec3 size) {
    uint touched = 0u;
    float cell_units = 0.0;
    for (uint i = 0u; i < 8u; ++i) {
        uvec3 v = 2u * c + uvec3(i & 1u, (i >> 1u) & 1u, (i >> 2u) & 1u);
        if (any(greaterThanEqual(v, size))) continue;
        uint units = imageLoad(voxel_length, ivec3(v)).r;
        imageStore(density_out, ivec3(v), vec4(float(units) / float(LENGTH_FIXED_ONE)));
        cell_units += float(units);
        if (units > 0u) touched |= neighbour_mask(axis_offsets(v - brick * OCCUPANCY_CELL));
    }
    if (any(greaterThanEqual(2u * c, size))) return touched;
    float m[MOMENT_SUMS];
    for (int k = 0; k < MOMENT_SUMS; ++k) {
        m[k] = float(imageLoad(voxel_moments, ivec3(MOMENT_SUMS * int(c.x) + k, c.yz)).r);
    }
    // t is a unit vector: the diagonal sums to the cell's weighted length (rounded apart).
    float trace = cell_units * (float(MOMENT_FIXED_ONE) / float(LENGTH_FIXED_ONE));
    float zz = max(trace - m[0] - m[1], 0.0);
    float sum = m[0] + m[1] + zz;
    vec4 a = vec4(1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0, 0.0);
    vec4 b = vec4(0.0);
    if (sum > 0.0) {
        a = vec4(m[0], m[1], zz, m[2]) / sum;
        b = vec4(m[3], m[4], 0.0, 0.0) / sum;
    }
    imageStore(moments_a_out, ivec3(c), a);
    imageStore(moments_b_out, ivec3(c), b);
    return touched;
}

void main() {
    LOAD_FRAME
    uvec3 size = frame.volume_size.xyz;
    ivec3 grid = ivec3(brick_grid());
    for (uint i = gl_WorkGroupID.x; i < bricks.count; i += gl_NumWorkGroups.x) {
        uvec3 brick = brick_coords(bricks.data[bricks.cells + i]);
        uint touched = subgroupOr(build_cell(brick, brick * (OCCUPANCY_CELL / 2u) + gl_LocalInvocationID, size));
        if (subgroupElect()) {
            while (touched != 0u) {
                int k = findLSB(touched);
                touched &= touched - 1u;
                ivec3 offset = ivec3(k % 3, (k / 3) % 3, k / 9) - 1;
                imageStore(occupancy, clamp(ivec3(brick) + offset, ivec3(0), grid - 1), uvec4(1u));
            }
        }
    }
}
