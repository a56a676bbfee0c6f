// Voxelization helpers shared by both modes: fixed-point voxel coordinates (1/VOXEL_FIXED_ONE voxel)
// so that the GPU walk and its CPU reference agree exactly.
layout(set = 0, binding = BINDING_HAIR_POSITIONS, std430) readonly buffer Positions { vec4 positions[]; };
layout(set = 0, binding = BINDING_HAIR_TANGENTS, std430) readonly buffer Tangents { vec4 tangents[]; };
layout(set = 0, binding = BINDING_HAIR_INDICES, std430) readonly buffer Indices { uint indices[]; };
layout(set = 0, binding = BINDING_VOXEL_COUNTS, r32ui) uniform coherent uimage3D voxel_counts;
// Tangent sums as three ints per voxel side by side along x (an image: no binding-size limit).
layout(set = 0, binding = BINDING_VOXEL_TANGENT_SUMS, r32i) uniform coherent iimage3D tangent_sums;
layout(set = 0, binding = BINDING_VOLUME_INFO, std430) coherent buffer VolumeInfo { uint max_count; uint elements; } info;

ivec3 to_fixed(vec3 world) {
    vec3 q = floor((world - frame.volume_origin.xyz) * frame.voxel_scale.xyz);
    ivec3 limit = ivec3(frame.volume_size.xyz) * VOXEL_FIXED_ONE - 1;
    return clamp(ivec3(q), ivec3(0), limit);
}

shared uint group_max;

void add_to_voxel(ivec3 v, ivec3 tangent_q, inout uint local_max) {
    uint before = imageAtomicAdd(voxel_counts, v, 1u);
    local_max = max(local_max, before + 1u);
    imageAtomicAdd(tangent_sums, ivec3(3 * v.x + 0, v.y, v.z), tangent_q.x);
    imageAtomicAdd(tangent_sums, ivec3(3 * v.x + 1, v.y, v.z), tangent_q.y);
    imageAtomicAdd(tangent_sums, ivec3(3 * v.x + 2, v.y, v.z), tangent_q.z);
}

ivec3 quantize_tangent(vec3 t) {
    return ivec3(round(clamp(t, -1.0, 1.0) * float(TANGENT_QUANTUM)));
}
