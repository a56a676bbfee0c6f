#version 460
// Turn the atomic counts into sampled volumes: density normalized by the busiest voxel, the
// mean tangent, and a coarse occupancy grid (dilated by one voxel, so that skipping empty
// cells never skips a sample that trilinear filtering would have seen as non-zero).
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;
#include "common/frame.glsl"

layout(set = 0, binding = BINDING_VOXEL_COUNTS, r32ui) uniform readonly uimage3D voxel_counts;
layout(set = 0, binding = BINDING_VOXEL_TANGENT_SUMS, r32i) uniform readonly iimage3D tangent_sums;
layout(set = 0, binding = BINDING_VOLUME_INFO, std430) readonly buffer VolumeInfo { uint max_count; uint elements; } info;
layout(set = 0, binding = BINDING_DENSITY_OUT, r8) uniform writeonly image3D density_out;
layout(set = 0, binding = BINDING_TANGENT_OUT, rgba8_snorm) uniform writeonly image3D tangent_out;
layout(set = 0, binding = BINDING_OCCUPANCY_OUT, r32ui) uniform writeonly uimage3D occupancy;

void main() {
    uvec3 size = frame.volume_size.xyz;
    if (any(greaterThanEqual(gl_GlobalInvocationID, size))) return;
    ivec3 v = ivec3(gl_GlobalInvocationID);
    uint count = imageLoad(voxel_counts, v).r;
    float density = info.max_count > 0u ? float(count) / float(info.max_count) : 0.0;
    imageStore(density_out, v, vec4(density));
    vec3 tangent = vec3(0.0);
    if (count > 0u) {
        vec3 sum = vec3(imageLoad(tangent_sums, ivec3(3 * v.x, v.y, v.z)).r,
                        imageLoad(tangent_sums, ivec3(3 * v.x + 1, v.y, v.z)).r,
                        imageLoad(tangent_sums, ivec3(3 * v.x + 2, v.y, v.z)).r);
        tangent = length(sum) > 0.0 ? normalize(sum) : vec3(0.0);
        int cell = int(frame.volume_size.w);
        ivec3 cells = (ivec3(size) + cell - 1) / cell;
        for (int i = 0; i < 8; ++i) {
            ivec3 corner = v + ivec3(i & 1, (i >> 1) & 1, (i >> 2) & 1) * 2 - 1;
            imageStore(occupancy, clamp(corner / cell, ivec3(0), cells - 1), uvec4(1u));
        }
    }
    imageStore(tangent_out, v, vec4(tangent, 0.0));
}
