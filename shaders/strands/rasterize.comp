#version 460
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_vote : require
#extension GL_KHR_shader_subgroup_arithmetic : require
#extension GL_KHR_shader_subgroup_ballot : require
#define FRAME_IN_PRIVATE_MEMORY
// The compute rasterizer for transparent, anti-aliased strands (`strand_rasterizer =
// compute`): one invocation per strand and copy walks its segments in order (each shared
// vertex shaded once; far away, a few consecutive segments as one chord: render/segment_lod.rs),
// and for each segment the pixels its anti-aliased band covers,
// appending them to the per-pixel linked list with the look of the line pipeline
// (strand_surface.glsl) and the same depth test against opaque geometry. On a CPU driver a
// line pipeline pays per primitive and per 4x4 block of a thin line; a segment walking its
// own few dozen pixels pays for those alone. It walks the pixels once, taking nodes from its
// own reservations (PPLL_CHUNK_NODES, src/shader_interface.rs, says why and how many):
// counting them first to reserve a segment's nodes exactly cost a second walk.
//
// With occlusion culling (render/occlusion.rs) a pixel behind the occlusion depth is dropped
// before it is shaded or linked. (Passing over whole hidden segments before lighting them,
// tested in pieces of OCCLUSION_TILE pixels, measured slower on lavapipe, also in one flat
// loop over strands and segments that let each lane pass over its own: 41% of the default
// view's segments hidden, its pass 307 against 296 ms; the bear's 16%, 385 against 311.)
//
// Reads: frame uniforms, instances, hair positions / tangents / colours / indices, shadow
// map, volume, scene depth, occlusion depth. Writes: the linked list (heads, counter, nodes).
layout(local_size_x = 64) in;

#include "common/frame.glsl"
#include "common/color.glsl"

layout(set = 0, binding = BINDING_SHADOW_MAP) uniform sampler2D shadow_map;
#include "common/adsm.glsl"
#include "volume/sample_volume.glsl"
#include "common/instances.glsl"
#include "common/kajiya_kay.glsl"
#include "strand_surface.glsl"
#include "strand_vertex.glsl"
#include "ppll/ppll.glsl"
#include "common/strand_lod.glsl"

// Per strand, where its segments end in the index list (in segments).
layout(set = 0, binding = BINDING_STRAND_SEGMENT_ENDS) uniform usamplerBuffer strand_segment_ends;
layout(set = 0, binding = BINDING_SCENE_DEPTH) uniform sampler2D scene_depth;
// Where the hair hides everything behind it (render/occlusion.rs), per OCCLUSION_TILE² pixels.
layout(set = 0, binding = BINDING_OCCLUSION_DEPTH, r32f) uniform readonly image2D occlusion_depth;

layout(push_constant) uniform Push {
    // The screen tile drawn: pixels [tile.xy, tile.zw).
    ivec4 tile;
    // Strands drawn (a prefix of the style's) by the nearest copy, which draws the most.
    uint strands;
    // Instance entry of the first rasterized copy's own level: x its strands (a whole number),
    // y the opacity of one of them.
    uint copy_lods_at;
    // 1 when the frame draws meshes: test against their depth (0: it would always pass).
    uint depth_test;
    // 1 when the occlusion depth holds this frame's (occlusion culling).
    uint occlusion;
} push;

// Fragments too faint to change an 8-bit pixel (as the line pipeline's).
const float MIN_ALPHA = 0.5 / 255.0;
// Pixels of a band column counted past its exact edge, against rounding.
const float BAND_MARGIN = 1e-3;

// This invocation's reserved nodes: the next one and how many are left.
uint next_node = 0u;
uint nodes_left = 0u;

// A node for a fragment, with at most `candidates` pixels of the segment left to walk (this
// one included): a new reservation takes no more nodes than those could use, so what an
// invocation leaves unused is at most its last segment's culled pixels, even where a strand
// has only a few fragments (far copies of a crowd). The lanes that need nodes reserve
// together, one atomic per subgroup: a far strand's short segments reserve a few nodes each,
// and one atomic per lane on the shared counter took 40% of the pass (ponytail, 8 radii).
uint take_node(uint candidates) {
    bool needs = nodes_left == 0u;
    if (subgroupAny(needs)) {
        uint wanted = needs ? min(uint(PPLL_CHUNK_NODES), candidates) : 0u;
        uint total = subgroupAdd(wanted);
        uint first = 0u;
        if (subgroupElect()) first = atomicAdd(ppll_fragments, total);
        first = subgroupBroadcastFirst(first) + subgroupExclusiveAdd(wanted);
        if (needs) {
            next_node = first;
            nodes_left = wanted;
        }
    }
    --nodes_left;
    return next_node++;
}

// The occlusion texel that bounds the hair's depth at `pixel` (occlusion_dilate.comp): the
// square of ray centres around it.
ivec2 occlusion_texel(ivec2 pixel) {
    return (pixel + int(OCCLUSION_TILE / 2u)) / int(OCCLUSION_TILE);
}

// Cut [t0, t1] of a segment to where the plane function f (fa at 0, fb at 1) is >= 0.
void clip_to(float fa, float fb, inout float t0, inout float t1) {
    if (fa < 0.0 && fb < 0.0) {
        t1 = -1.0;
    } else if (fa < 0.0) {
        t0 = max(t0, fa / (fa - fb));
    } else if (fb < 0.0) {
        t1 = min(t1, fa / (fa - fb));
    }
}

// Column m of a band (major axis m, centre line q0 + t (1, slope)): its first pixel along
// the minor axis and how many (at least 1, so that the walk always moves on).
ivec2 band_column(vec2 q0, float slope, float half_minor, int m) {
    float centre = q0.y + (float(m) + 0.5 - q0.x) * slope;
    int first = int(floor(centre - half_minor - 0.5)) + 1;
    int last = int(ceil(centre + half_minor - 0.5 + BAND_MARGIN)) - 1;
    return ivec2(first, max(last - first + 1, 1));
}

// `hair_alpha`: the strands' opacity; `lod_exponent`: what the level of detail raises each
// fragment's opacity by (common/strand_lod.glsl).
void rasterize_segment(StrandVertex a, StrandVertex b, vec4 instance, float hair_alpha, float lod_exponent) {
    vec4 clip_a = frame.view_proj * vec4(a.world, 1.0);
    vec4 clip_b = frame.view_proj * vec4(b.world, 1.0);
    // The part within the depth range, 0 <= z <= w (the near and far planes).
    float t0 = 0.0;
    float t1 = 1.0;
    clip_to(clip_a.z, clip_b.z, t0, t1);
    clip_to(clip_a.w - clip_a.z, clip_b.w - clip_b.z, t0, t1);
    if (t0 >= t1) return;
    vec4 c0 = mix(clip_a, clip_b, t0);
    vec4 c1 = mix(clip_a, clip_b, t1);
    vec2 p0 = (c0.xy / c0.w * 0.5 + 0.5) * frame.viewport.xy;
    vec2 p1 = (c1.xy / c1.w * 0.5 + 0.5) * frame.viewport.xy;
    float z0 = c0.z / c0.w;
    float z1 = c1.z / c1.w;
    float iw0 = 1.0 / c0.w;
    float iw1 = 1.0 / c1.w;
    vec2 delta = p1 - p0;
    float len = length(delta);
    if (len < 1e-6) return;
    vec2 dir = delta / len;
    // Coverage is zero from half a width plus half a pixel off the centre line; in world
    // widths the width is widest at one end (thickness over depth is monotonic).
    StrandLook look = strand_look();
    float widest = max(strand_width_and_fade(look, mix(a.world, b.world, t0), mix(a.thickness, b.thickness, t0)).x,
                       strand_width_and_fade(look, mix(a.world, b.world, t1), mix(a.thickness, b.thickness, t1)).x);
    float reach = 0.5 * widest + 0.5;
    // Walk the major axis; per step, the minor span of the band.
    bool x_major = abs(delta.x) >= abs(delta.y);
    vec2 q0 = x_major ? p0 : p0.yx;
    vec2 dq = x_major ? delta : delta.yx;
    ivec2 lo = x_major ? push.tile.xy : push.tile.yx;
    ivec2 hi = x_major ? push.tile.zw : push.tile.wz;
    float slope = dq.y / dq.x;
    // A pixel is in the band when its centre is under `reach` from the centre line: within
    // half_minor of it along the minor axis. Along the major axis the band reaches past the
    // ends by reach × the minor share of the direction.
    float half_minor = reach * len / abs(dq.x);
    float overhang = reach * abs(dq.y) / len;
    int major_begin = max(int(ceil(min(q0.x, q0.x + dq.x) - overhang - 0.5)), lo.x);
    int major_end = min(int(floor(max(q0.x, q0.x + dq.x) + overhang - 0.5)) + 1, hi.x);
    float level = instance.w;
    // One flat loop over the band's columns and each column's pixels: lanes of a SIMD CPU
    // driver then diverge only in their trip counts, not in a nested loop's. A column holds
    // the pixels whose centres lie within half_minor of the centre line, with a margin for
    // rounding (the distance test below decides): a tilted thin strand's columns hold 2 or 3
    // pixels, where a fixed ceil(2 half_minor) walked 3 in each.
    int span = int(ceil(2.0 * half_minor)) + 1;
    int m = major_begin;
    int j = 0;
    ivec2 minor = band_column(q0, slope, half_minor, m);
    while (m < major_end) {
        int n = minor.x + j;
        ivec2 pixel = x_major ? ivec2(m, n) : ivec2(n, m);
        // At most this many pixels of the band are left, this one included.
        uint left = uint((major_end - m) * span - j);
        if (++j >= minor.y) {
            j = 0;
            ++m;
            minor = band_column(q0, slope, half_minor, m);
        }
        if (n < lo.y || n >= hi.y) continue;
        vec2 offset = vec2(pixel) + 0.5 - p0;
        // Half-open along the segment, so that a strand's joints are covered once.
        float t = dot(offset, dir) / len;
        float distance = abs(offset.x * dir.y - offset.y * dir.x);
        if (t < 0.0 || t >= 1.0 || distance >= reach) continue;
        float z = mix(z0, z1, t);
        if (push.depth_test != 0u && z >= texelFetch(scene_depth, pixel, 0).r) continue;
        if (push.occlusion != 0u && z > imageLoad(occlusion_depth, occlusion_texel(pixel)).r) continue;
        // Perspective-correct position along the clipped part, then the segment.
        float s = t * iw1 / mix(iw0, iw1, t);
        float u = mix(t0, t1, s);
        vec3 world = mix(a.world, b.world, u);
        vec2 width_fade = strand_width_and_fade(look, world, mix(a.thickness, b.thickness, u));
        float covered = mix(a.color.a, b.color.a, u) * hair_alpha * width_fade.y * box_coverage(distance, width_fade.x);
        float alpha = strand_lod_opacity(covered, lod_exponent) * strand_level_weight(look, pixel, level);
        if (alpha < MIN_ALPHA) continue;
        vec3 color = strand_color(mix(a.color.rgb, b.color.rgb, u), mix(a.cosines, b.cosines, u),
                                  mix(a.visibility, b.visibility, u));
        ppll_insert_at(take_node(left), pixel, vec4(color, alpha), z);
    }
}

// This workgroup's share of its copy's strands, their volume lighting cached or marched.
void rasterize_strands(bool cached_lighting) {
    // One row of workgroups per rasterized copy (they come first in the instance list), each
    // with its own strand level of detail: a far copy of a crowd draws fewer, more opaque strands.
    vec4 instance = instances[gl_WorkGroupID.y];
    // x strands drawn, y hair alpha, z target ratio (common/strand_lod.glsl), w segments per
    // chord (render/segment_lod.rs).
    vec4 copy_lod = instances[push.copy_lods_at + gl_WorkGroupID.y];
    uint per_chord = max(uint(copy_lod.w + 0.5), 1u);
    uint strands = min(uint(copy_lod.x + 0.5), push.strands);
    uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    for (uint strand = gl_GlobalInvocationID.x; strand < strands; strand += stride) {
        uint first = strand == 0u ? 0u : texelFetch(strand_segment_ends, int(strand) - 1).r;
        uint last = texelFetch(strand_segment_ends, int(strand)).r;
        if (first == last) continue;
        float lod_exponent = strand_lod_exponent(copy_lod.z, hair_tangent(hair_index(2u * first)).w);
        uint shaded = 0xffffffffu;
        StrandVertex b;
        for (uint segment = first; segment < last;) {
            // A chord over the segments [segment, end), up to per_chord of them; the last
            // segment (the tip fade's) on its own.
            uint end = segment + 1u >= last ? last : min(segment + per_chord, last - 1u);
            uint ia = hair_index(2u * segment);
            uint ib = hair_index(2u * end - 1u);
            segment = end;
            // The previous chord's end is this one's start unless a zero-length segment
            // between them was dropped.
            StrandVertex a = ia == shaded ? b : strand_vertex_lit(cached_lighting, ia, instance);
            b = strand_vertex_lit(cached_lighting, ib, instance);
            shaded = ib;
            rasterize_segment(a, b, instance, copy_lod.y, lod_exponent);
        }
    }
}

void main() {
    LOAD_FRAME
    // One copy of the walk per lighting source, each with only its own lookups in its loop.
    if (frame.volume_flags.y != 0u) {
        rasterize_strands(true);
    } else {
        rasterize_strands(false);
    }
    // The rest of the last chunk stays unused: counted, so that the stats report fragments.
    if (nodes_left > 0u) atomicAdd(ppll_unused, nodes_left);
}
