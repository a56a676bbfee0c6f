// One strand vertex as both strand rasterizers see it (the line pipeline's vertex stage and
// the compute rasterizer): pulled from the hair's buffers (common/hair_data.glsl), with its
// shadow, AO and Kajiya-Kay cosines evaluated once per vertex. Needs common/frame.glsl,
// common/color.glsl, the shadow map, common/adsm.glsl, volume/sample_volume.glsl,
// common/instances.glsl, common/kajiya_kay.glsl and strands/strand_surface.glsl included
// before it.

#include "common/hair_data.glsl"

struct StrandVertex {
    vec3 world;
    vec3 tangent;
    // Linear rgb, alpha = 1 - transparency.
    vec4 color;
    // Pixel widths: relative to the style's base thickness (the tip fade). World widths: the
    // strand's width in world units (thickness × thickness_scale).
    float thickness;
    // x shadow, y ambient occlusion.
    vec2 visibility;
    // Kajiya-Kay's cos(T, L) and cos(T, V) (strand_surface.glsl, strand_cosines).
    vec2 cosines;
    // The strand's LOD factor (hair/lod_order.rs: density times the surface weight), the
    // same at each of its vertices.
    float lod_factor;
};

// A strand vertex at style-space point `p` (xyz, w thickness) without its light
// (`visibility` left at 1).
StrandVertex strand_vertex_at(uint index, vec4 p, vec4 instance) {
    vec4 packed = unpackUnorm4x8(hair_color(index));
    vec3 srgb = frame.hair_tint.w > 0.5 ? frame.hair_tint.rgb : packed.rgb;
    StrandVertex v;
    v.world = p.xyz + instance.xyz;
    vec4 t = hair_tangent(index);
    v.tangent = t.xyz;
    v.lod_factor = t.w;
    v.color = vec4(srgb_to_linear(srgb), packed.a);
    v.thickness = frame.widths.x > 0.5 ? p.w * frame.widths.z * frame.shading.w : min(p.w * frame.shading.w, 1.0);
    v.cosines = strand_cosines(v.tangent, v.world);
    v.visibility = vec2(1.0);
    return v;
}

// The shadow (x) and ambient occlusion (y) at a vertex drawn at `world`, style-space `p`
// (the volume lies in the style's own space: it is sampled at the untranslated point).
// `cached_lighting`: volume shadows and AO from the cached volumes, else marched per vertex
// (a constant where the caller loops: sample_volume.glsl, volume_visibility_from).
// Per vertex: they vary slowly along a strand.
vec2 strand_visibility(bool cached_lighting, vec3 p, vec3 world, vec4 instance) {
    vec2 visibility = vec2(1.0);
    if (frame.flags.y == SHADOWS_ADSM) {
        visibility.x = adsm_visibility(world, frame.shading.z);
    } else if (frame.flags.y == SHADOWS_VOLUME) {
        visibility.x = volume_visibility_from(cached_lighting, p, instance.xyz);
    }
    if (frame.ao.y > 0.5) {
        visibility.y = volume_ambient_occlusion_from(cached_lighting, p, instance.xyz);
    }
    return visibility;
}

// A strand vertex without its light: the compute rasterizer takes the light from its cache
// where it can (render/vertex_light.rs).
StrandVertex strand_vertex_unlit(uint index, vec4 instance) {
    return strand_vertex_at(index, hair_position(index), instance);
}

StrandVertex strand_vertex_lit(bool cached_lighting, uint index, vec4 instance) {
    vec4 p = hair_position(index);
    StrandVertex v = strand_vertex_at(index, p, instance);
    v.visibility = strand_visibility(cached_lighting, p.xyz, v.world, instance);
    return v;
}

StrandVertex strand_vertex(uint index, vec4 instance) {
    return strand_vertex_lit(frame.volume_flags.y != 0u, index, instance);
}
