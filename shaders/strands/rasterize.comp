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
// map, volume, scene depth, occlusion depth, the vertex light cache. Writes: the linked list
// (heads, counter, nodes), the vertex light cache (a frame that stores it).
#include "common/frame.glsl"
layout(local_size_x = STRAND_WALK_BLOCK) in;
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
#include "vertex_light.glsl"

// Per strand of the order: r where its segments end in the index list (in segments), g the
// strand that invocation slot walks (render/strand_walk.rs: lanes side by side walk strands of
// about one length).
layout(set = 0, binding = BINDING_STRAND_WALK) uniform usamplerBuffer strand_walk;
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
    // 1 when a sub-pixel strand may leave one fragment per column (`strand_lod`, `column_lod`).
    uint one_per_column;
    // Instance entry of the first rasterized copy's vertex light cache mode (x: LIGHT_CACHE_OFF,
    // _STORE: light from the cached volumes and store, or _READ).
    uint copy_lights_at;
    // Words per slot of the vertex light cache (the style's strand points); copy n's slot is n.
    uint light_slot_points;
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

// A segment's band in its major / minor axes: from q0 along dq, the centre line's slope, and
// how far from it along the minor axis a pixel centre may lie.
struct Band {
    vec2 q0;
    float slope;
    float half_minor;
    // The slab 0 <= t < 1 (the segment's own pixels, t along it) in a column at `along` from
    // q0 lies between minor offsets -along * slab.x and that + slab.y (slab.x = dq.x / dq.y,
    // slab.y = |dq|² / dq.y); slab.z is 1 where a tilted segment makes the slab worth cutting.
    vec3 slab;
};

// Column m of a band: its first pixel along the minor axis and how many (at least 1, so that
// the walk always moves on). The pixels lie within half_minor of the centre line and within
// the slab: the band's parallelogram reaches past a tilted segment's ends into its neighbours'
// pixels, which the walk would only reject (a quarter of the steps far away: the bear at 8
// radii walked 1.60M pixels for 1.00M fragments, 1.18M with the slab; the same image).
ivec2 band_column(Band band, int m) {
    float along = float(m) + 0.5 - band.q0.x;
    float centre = band.q0.y + along * band.slope;
    float low = centre - band.half_minor;
    float high = centre + band.half_minor + BAND_MARGIN;
    if (band.slab.z > 0.0) {
        float a = -along * band.slab.x;
        float b = a + band.slab.y;
        // Relative slack for the rounding of far-off-screen ends; the walk's own test decides.
        float slack = BAND_MARGIN + 1e-6 * (abs(a) + abs(b));
        low = max(low, band.q0.y + min(a, b) - slack);
        high = min(high, band.q0.y + max(a, b) + slack);
    }
    int first = int(floor(low - 0.5)) + 1;
    int last = int(ceil(high - 0.5)) - 1;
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
    // Under the level of detail a strand no wider than a pixel leaves one fragment per column,
    // at the pixel nearest its centre line, instead of the two or three of its anti-aliased
    // footprint, where that one fragment can stop all the light the footprint's would: the
    // column's two pixels, covered c (1 - f) and c f (f the centre line's offset from the
    // nearer pixel's centre, c the column's share of a pixel's area), stop
    // 2 - (1 - o c (1 - f))^e - (1 - o c f)^e of a pixel's light together (o the strand's
    // opacity, e the level of detail's exponent), at most 2 (1 - (1 - o c / 2)^e) at f = 1/2,
    // which must stay within one pixel's. A strand the level of detail raises far (e above
    // about 2.4 at alpha 0.5) keeps its footprint: one pixel cannot stop what its stand-ins
    // would over two (README "Measured: one fragment per column").
    // Walk the major axis; per step, the minor span of the band.
    bool x_major = abs(delta.x) >= abs(delta.y);
    vec2 q0 = x_major ? p0 : p0.yx;
    vec2 dq = x_major ? delta : delta.yx;
    // A column's share of a pixel-wide line's area.
    float secant = len / abs(dq.x);
    float opacity_bound = max(a.color.a, b.color.a) * hair_alpha;
    bool one_per_column = push.one_per_column != 0u && widest <= 1.0
        && 2.0 * strand_lod_opacity(min(0.5 * opacity_bound * widest * secant, 1.0), lod_exponent) <= 1.0;
    ivec2 lo = x_major ? push.tile.xy : push.tile.yx;
    ivec2 hi = x_major ? push.tile.zw : push.tile.wz;
    // A pixel is in the band when its centre is under `reach` from the centre line: within
    // half_minor of it along the minor axis. Along the major axis the band reaches past the
    // ends by reach × the minor share of the direction. One fragment per column: the columns
    // whose centres the segment spans (half-open, so a strand's joints share none), each at
    // the pixel nearest the centre line.
    Band band;
    band.q0 = q0;
    band.slope = dq.y / dq.x;
    band.half_minor = one_per_column ? 0.5 : reach * secant;
    bool tilted = abs(dq.y) > 1e-6 * abs(dq.x);
    band.slab = vec3(tilted ? dq.x / dq.y : 0.0, tilted ? dot(dq, dq) / dq.y : 0.0, tilted && !one_per_column ? 1.0 : 0.0);
    float overhang = one_per_column ? 0.0 : reach * abs(dq.y) / len;
    int major_begin = max(int(ceil(min(q0.x, q0.x + dq.x) - overhang - 0.5)), lo.x);
    int major_end = min(int(floor(max(q0.x, q0.x + dq.x) + overhang - 0.5)) + 1, hi.x);
    float level = instance.w;
    // One flat loop over the band's columns and each column's pixels: lanes of a SIMD CPU
    // driver then diverge only in their trip counts, not in a nested loop's. A column holds
    // the pixels whose centres lie within half_minor of the centre line, with a margin for
    // rounding (the distance test below decides): a tilted thin strand's columns hold 2 or 3
    // pixels, where a fixed ceil(2 half_minor) walked 3 in each.
    int span = int(ceil(2.0 * band.half_minor)) + 1;
    int m = major_begin;
    int j = 0;
    ivec2 minor = band_column(band, m);
    while (m < major_end) {
        int n = minor.x + j;
        ivec2 pixel = x_major ? ivec2(m, n) : ivec2(n, m);
        // At most this many pixels of the band are left, this one included.
        uint left = uint((major_end - m) * span - j);
        if (++j >= minor.y) {
            j = 0;
            ++m;
            minor = band_column(band, m);
        }
        vec2 offset = vec2(pixel) + 0.5 - p0;
        float t;
        float distance = 0.0;
        if (n < lo.y || n >= hi.y) continue;
        // One fragment per column: the share of the column's coverage its other pixel holds.
        float straddle = 0.0;
        if (one_per_column) {
            // Along the segment by the column; the pixel whose centre lies within half a pixel
            // of the centre line (along the minor axis) takes the column. The line straddles it
            // and the next pixel towards the line, which a box filter across a line of a pixel
            // or less gives the line's offset of the column's coverage.
            vec2 o = x_major ? offset : offset.yx;
            t = o.x / dq.x;
            // Half-open across the column too: a line on a pixel edge belongs to the pixel
            // above it along the minor axis, not to neither.
            float centre = o.x * band.slope - o.y;
            if (t < 0.0 || t >= 1.0 || centre < -0.5 || centre >= 0.5) continue;
            straddle = abs(centre);
        } else {
            // Half-open along the segment, so that a strand's joints are covered once.
            t = dot(offset, dir) / len;
            distance = abs(offset.x * dir.y - offset.y * dir.x);
            if (t < 0.0 || t >= 1.0 || distance >= reach) continue;
        }
        float z = mix(z0, z1, t);
        if (push.depth_test != 0u && z >= texelFetch(scene_depth, pixel, 0).r) continue;
        if (push.occlusion != 0u && z > imageLoad(occlusion_depth, occlusion_texel(pixel)).r) continue;
        // Perspective-correct position along the clipped part, then the segment.
        float s = t * iw1 / mix(iw0, iw1, t);
        float u = mix(t0, t1, s);
        vec3 world = mix(a.world, b.world, u);
        vec2 width_fade = strand_width_and_fade(look, world, mix(a.thickness, b.thickness, u));
        // One fragment per column stops what the column's two pixels would, from its whole
        // share of coverage, width × secant of a pixel's area.
        float coverage = one_per_column ? width_fade.x * secant : box_coverage(distance, width_fade.x);
        float covered = min(mix(a.color.a, b.color.a, u) * hair_alpha * width_fade.y * coverage, 1.0);
        float stopped = one_per_column
            ? strand_lod_opacity(covered * (1.0 - straddle), lod_exponent) + strand_lod_opacity(covered * straddle, lod_exponent)
            : strand_lod_opacity(covered, lod_exponent);
        float alpha = min(stopped, 1.0) * strand_level_weight(look, pixel, level);
        if (alpha < MIN_ALPHA) continue;
        vec3 color = strand_color(mix(a.color.rgb, b.color.rgb, u), mix(a.cosines, b.cosines, u),
                                  mix(a.visibility, b.visibility, u));
        ppll_insert_at(take_node(left), pixel, vec4(color, alpha), z);
    }
}

// Where a walk's vertices take their shadow and AO from: the vertex light cache (a copy whose
// slot holds its light this frame), the cached volumes or a march per vertex (sample_volume.glsl). A constant at each call: each walk has only its own lookups in
// its loop.
const int LIGHT_FROM_CACHE = 0;
const int LIGHT_CACHED_VOLUMES = 1;
const int LIGHT_MARCHED = 2;

// `store`: light from the cached volumes into the cache too (a copy whose light changed); the
// vertex then takes the cache's fixed point, so that the frames that read it back draw what
// this one drew. `slot`: the copy's first word in the cache.
StrandVertex vertex_with_light(int source, uint index, vec4 instance, bool store, uint slot) {
    if (source == LIGHT_FROM_CACHE) {
        StrandVertex v = strand_vertex_unlit(index, instance);
        v.visibility = vertex_light_unpack(imageLoad(vertex_light, int(slot + index)).r);
        return v;
    }
    StrandVertex v = strand_vertex_lit(source == LIGHT_CACHED_VOLUMES, index, instance);
    if (store) {
        uint word = vertex_light_pack(v.visibility);
        imageStore(vertex_light, int(slot + index), uvec4(word));
        v.visibility = vertex_light_unpack(word);
    }
    return v;
}

// This workgroup's share of its copy's strands, their light from `source`; `store`: the copy
// stores its light in its slot of the vertex light cache.
void rasterize_strands(int source, bool store) {
    // One row of workgroups per rasterized copy (they come first in the instance list), each
    // with its own strand level of detail: a far copy of a crowd draws fewer, more opaque strands.
    vec4 instance = instances[gl_WorkGroupID.y];
    // x strands drawn, y hair alpha, z target ratio (common/strand_lod.glsl), w segments per
    // chord (render/segment_lod.rs).
    vec4 copy_lod = instances[push.copy_lods_at + gl_WorkGroupID.y];
    uint per_chord = max(uint(copy_lod.w + 0.5), 1u);
    uint strands = min(uint(copy_lod.x + 0.5), push.strands);
    uint stride = gl_NumWorkGroups.x * gl_WorkGroupSize.x;
    uint slot_start = gl_WorkGroupID.y * push.light_slot_points;
    // The slots of every block that holds a drawn strand; a slot whose strand lies past the
    // drawn prefix (in the last such block) walks nothing.
    uint slots = min((strands + STRAND_WALK_BLOCK - 1u) / STRAND_WALK_BLOCK * STRAND_WALK_BLOCK, uint(textureSize(strand_walk)));
    for (uint slot = gl_GlobalInvocationID.x; slot < slots; slot += stride) {
        uint strand = texelFetch(strand_walk, int(slot)).g;
        if (strand >= strands) continue;
        uint first = strand == 0u ? 0u : texelFetch(strand_walk, int(strand) - 1).r;
        uint last = texelFetch(strand_walk, int(strand)).r;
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
            StrandVertex a = ia == shaded ? b : vertex_with_light(source, ia, instance, store, slot_start);
            b = vertex_with_light(source, ib, instance, store, slot_start);
            shaded = ib;
            rasterize_segment(a, b, instance, copy_lod.y, lod_exponent);
        }
    }
}

void main() {
    LOAD_FRAME
    // One copy of the walk per lighting source, each with only its own lookups in its loop
    // (a CPU driver runs a branch's code under a mask even where no lane takes it: lit inline
    // under a cache test, the bear's walk at 8 radii took 108 against 75 ms without).
    // Each row of workgroups is one copy (render/vertex_light.rs: its mode; its slot is its row).
    uint light_cache = uint(instances[push.copy_lights_at + gl_WorkGroupID.y].x + 0.5);
    if (light_cache == LIGHT_CACHE_READ) {
        rasterize_strands(LIGHT_FROM_CACHE, false);
    } else if (frame.volume_flags.y != 0u) {
        rasterize_strands(LIGHT_CACHED_VOLUMES, light_cache == LIGHT_CACHE_STORE);
    } else {
        rasterize_strands(LIGHT_MARCHED, false);
    }
    // The rest of the last chunk stays unused: counted, so that the stats report fragments.
    if (nodes_left > 0u) atomicAdd(ppll_unused, nodes_left);
}
