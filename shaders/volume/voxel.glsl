// Voxelization helpers shared by both modes. Coordinates are fixed point (1/VOXEL_FIXED_ONE
// voxel) so that the walk and its CPU reference visit the same voxels. Each visit adds the
// strand length inside the voxel times the segment's opacity weight (its colour alpha × its
// relative thickness: the tip fade in pixel mode, the taper in world mode) to the voxel's
// length, and that length times the tangent's outer product t tᵀ to the tangent moments of
// its half-resolution cell: the far-field model of the strands (see sample_volume.glsl).
layout(set = 0, binding = BINDING_HAIR_POSITIONS, std430) readonly buffer Positions { vec4 positions[]; };
layout(set = 0, binding = BINDING_HAIR_TANGENTS, std430) readonly buffer Tangents { vec4 tangents[]; };
layout(set = 0, binding = BINDING_HAIR_COLORS, std430) readonly buffer Colors { uint colors[]; };
layout(set = 0, binding = BINDING_HAIR_INDICES, std430) readonly buffer Indices { uint indices[]; };
layout(set = 0, binding = BINDING_VOXEL_LENGTH, r32ui) uniform coherent uimage3D voxel_length;
// MOMENT_SUMS moments per half-resolution cell side by side along x (an image: no binding-size limit).
layout(set = 0, binding = BINDING_VOXEL_MOMENTS, r32i) uniform coherent iimage3D voxel_moments;
layout(set = 0, binding = BINDING_VOLUME_INFO, std430) readonly buffer VolumeInfo { uint elements; } info;
#include "volume/bricks.glsl"

ivec3 to_fixed(vec3 world) {
    vec3 q = floor((world - frame.volume_origin.xyz) * frame.voxel_scale.xyz);
    ivec3 limit = ivec3(frame.volume_size.xyz) * VOXEL_FIXED_ONE - 1;
    return clamp(ivec3(q), ivec3(0), limit);
}

#include "common/strand_lod.glsl"

// A point's opacity weight: colour alpha × thickness relative to the style's thickest, over
// its strand's kept share where the volume is built from the level of detail's subset (each
// drawn strand stands for 1 / share of them: the density stays).
float point_weight(uint i) {
    float weight = unpackUnorm4x8(colors[i]).a * min(positions[i].w * frame.shading.w, 1.0);
    return weight / strand_lod_kept(frame.voxel_scale.w, tangents[i].w);
}

// The length a segment's walk has left in its current half-resolution cell: its tangent
// moments go to the image once the walk leaves the cell (five atomics per cell, not per voxel).
struct MomentRun {
    ivec3 cell;
    float length_voxels;
};

MomentRun no_moments() {
    return MomentRun(ivec3(-1), 0.0);
}

void flush_moments(inout MomentRun run, vec3 t) {
    if (run.cell.x < 0 || run.length_voxels == 0.0) return;
    float m = run.length_voxels * float(MOMENT_FIXED_ONE);
    ivec3 c = run.cell;
    int x = MOMENT_SUMS * c.x;
    imageAtomicAdd(voxel_moments, ivec3(x + 0, c.yz), int(round(m * t.x * t.x)));
    imageAtomicAdd(voxel_moments, ivec3(x + 1, c.yz), int(round(m * t.y * t.y)));
    imageAtomicAdd(voxel_moments, ivec3(x + 2, c.yz), int(round(m * t.x * t.y)));
    imageAtomicAdd(voxel_moments, ivec3(x + 3, c.yz), int(round(m * t.x * t.z)));
    imageAtomicAdd(voxel_moments, ivec3(x + 4, c.yz), int(round(m * t.y * t.z)));
    run.length_voxels = 0.0;
}

// Add `length_voxels` (already times the weight) of a strand with unit tangent `t` to voxel v;
// its moments join `run` (flushed when the cell changes, and by the caller at the end).
void add_to_voxel(ivec3 v, float length_voxels, vec3 t, inout MomentRun run) {
    uint units = uint(round(length_voxels * float(LENGTH_FIXED_ONE)));
    if (units == 0u) return;
    if (imageAtomicAdd(voxel_length, v, units) == 0u) mark_brick(v);
    ivec3 cell = v / 2;
    if (cell != run.cell) {
        flush_moments(run, t);
        run.cell = cell;
    }
    run.length_voxels += length_voxels;
}
