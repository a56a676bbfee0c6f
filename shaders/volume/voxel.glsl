// Voxelization helpers shared by both modes. Coordinates are fixed point (1/VOXEL_FIXED_ONE
// voxel) so that the walk and its CPU reference visit the same voxels. Each visit adds the
// strand length inside the voxel times the segment's opacity weight (its colour alpha × its
// relative thickness: the tip fade in pixel mode, the taper in world mode) to the voxel's
// length, and that length times the tangent's outer product t tᵀ to the tangent moments of
// its half-resolution cell: the far-field model of the strands (see sample_volume.glsl).
#include "common/hair_data.glsl"
layout(set = 0, binding = BINDING_VOXEL_LENGTH, r32ui) uniform coherent uimage3D voxel_length;
// MOMENT_SUMS moments per half-resolution cell side by side along x (an image: no binding-size limit).
layout(set = 0, binding = BINDING_VOXEL_MOMENTS, r32i) uniform coherent iimage3D voxel_moments;
layout(set = 0, binding = BINDING_VOLUME_INFO, std430) readonly buffer VolumeInfo { uint elements; } info;
#include "volume/bricks.glsl"
#include "common/linear.glsl"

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
    float weight = unpackUnorm4x8(hair_color(i)).a * min(hair_position(i).w * frame.shading.w, 1.0);
    return weight / strand_lod_kept(frame.voxel_scale.w, hair_tangent(i).w);
}

// What an invocation's walk has yet to add: the length in the voxel it is in (added once the
// walk leaves it) and the tangent moments of the half-resolution cell it is in (five atomics
// once it leaves the cell). Consecutive visits, within a segment or across the invocation's
// segments, merge; each visit's length is rounded to fixed point on its own, as the CPU
// reference does, so the lengths equal it whatever merges.
struct ScatterRun {
    ivec3 voxel;
    uint units;
    ivec3 cell;
    vec4 moments_xx_yy_xy_xz;
    float moment_yz;
};

ScatterRun empty_run() {
    return ScatterRun(ivec3(-1), 0u, ivec3(-1), vec4(0.0), 0.0);
}

void flush_length(inout ScatterRun run) {
    if (run.units == 0u) return;
    if (imageAtomicAdd(voxel_length, run.voxel, run.units) == 0u) mark_brick(run.voxel);
    run.units = 0u;
}

void flush_moments(inout ScatterRun run) {
    if (run.cell.x < 0) return;
    vec4 a = run.moments_xx_yy_xy_xz * float(MOMENT_FIXED_ONE);
    float yz = run.moment_yz * float(MOMENT_FIXED_ONE);
    ivec3 c = run.cell;
    int x = MOMENT_SUMS * c.x;
    imageAtomicAdd(voxel_moments, ivec3(x + 0, c.yz), int(round(a.x)));
    imageAtomicAdd(voxel_moments, ivec3(x + 1, c.yz), int(round(a.y)));
    imageAtomicAdd(voxel_moments, ivec3(x + 2, c.yz), int(round(a.z)));
    imageAtomicAdd(voxel_moments, ivec3(x + 3, c.yz), int(round(a.w)));
    imageAtomicAdd(voxel_moments, ivec3(x + 4, c.yz), int(round(yz)));
    run.cell = ivec3(-1);
    run.moments_xx_yy_xy_xz = vec4(0.0);
    run.moment_yz = 0.0;
}

// Everything the walk still holds (at the end of the invocation).
void flush_run(inout ScatterRun run) {
    flush_length(run);
    flush_moments(run);
}

// Add `length_voxels` (already times the weight) of a strand with unit tangent `t` to voxel v.
void add_to_voxel(ivec3 v, float length_voxels, vec3 t, inout ScatterRun run) {
    uint units = uint(round(length_voxels * float(LENGTH_FIXED_ONE)));
    if (units == 0u) return;
    if (v != run.voxel) {
        flush_length(run);
        run.voxel = v;
    }
    run.units += units;
    ivec3 cell = v / 2;
    if (cell != run.cell) {
        flush_moments(run);
        run.cell = cell;
    }
    run.moments_xx_yy_xy_xz += length_voxels * vec4(t.x * t.x, t.y * t.y, t.x * t.y, t.x * t.z);
    run.moment_yz += length_voxels * t.y * t.z;
}

// Where the previous segment of this invocation ended, so that a segment starting there (the
// next one of the same strand) does not load its start again.
struct SegmentCursor {
    uint previous;
    vec3 end;
    float end_weight;
};

SegmentCursor no_segment() {
    return SegmentCursor(0xffffffffu, vec3(0.0), 0.0);
}

// Segment `segment` of the index list: its ends a and b and its opacity weight (the mean of
// its points'); a strand's next segment reuses this one's end.
void load_segment(uint segment, inout SegmentCursor cursor, out vec3 a, out vec3 b, out float weight) {
    uint ia = hair_index(2u * segment);
    uint ib = hair_index(2u * segment + 1u);
    a = cursor.end;
    float weight_a = cursor.end_weight;
    if (ia != cursor.previous) {
        a = hair_position(ia).xyz;
        weight_a = point_weight(ia);
    }
    b = hair_position(ib).xyz;
    float weight_b = point_weight(ib);
    cursor = SegmentCursor(ib, b, weight_b);
    weight = 0.5 * (weight_a + weight_b);
}

// The segments [first, end) of the index list this invocation walks.
uvec2 scatter_range() {
    uint first = linear_invocation() * SCATTER_SEGMENTS;
    return uvec2(first, min(first + SCATTER_SEGMENTS, info.elements));
}
