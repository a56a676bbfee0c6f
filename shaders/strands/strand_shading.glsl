// What a line-pipeline strand fragment looks like: Kajiya-Kay colour from the cosines and
// the self-shadowing the vertex stage interpolates, and the line-coverage alpha. Shared by
// the opaque and the linked-list fragment shaders; the look itself is strand_surface.glsl's.
#include "common/kajiya_kay.glsl"
#include "common/instances.glsl"
#include "strand_surface.glsl"
#include "common/strand_lod.glsl"

layout(location = 0) in vec3 world_position;
layout(location = 1) in vec3 world_tangent;
layout(location = 2) in vec4 base_color;
layout(location = 3) in float thickness;
layout(location = 4) in vec2 light_visibility;  // shadow and AO, evaluated per vertex
layout(location = 5) flat in float strand_level;
layout(location = 6) flat in float lod_exponent;  // transparent strands' (strands.vert)
layout(location = 7) in vec2 shading_cosines;  // Kajiya-Kay's, per vertex

// Fraction of this pixel covered by a line of `width` pixels through the projected strand
// centre.
float line_coverage(float width) {
    vec4 clip = frame.view_proj * vec4(world_position, 1.0);
    vec4 clip_dir = frame.view_proj * vec4(world_tangent, 0.0);
    vec2 centre = (clip.xy / clip.w * 0.5 + 0.5) * frame.viewport.xy;
    // Screen direction of the strand: the derivative of the projection along the tangent.
    vec2 along = (clip_dir.xy * clip.w - clip.xy * clip_dir.w) * frame.viewport.xy;
    vec2 offset = gl_FragCoord.xy - centre;
    float d = length(offset);
    if (dot(along, along) > 1e-12) {
        vec2 dir = normalize(along);
        d = abs(offset.x * dir.y - offset.y * dir.x);
    }
    return box_coverage(d, width);
}

// Linear colour (rgb) and alpha (a, not premultiplied) of this strand fragment, for a strand
// of opacity `strand_alpha` before coverage and tip fade, raised by the level of detail's
// `exponent` (common/strand_lod.glsl; 1: as it is) after them.
vec4 strand_fragment(float strand_alpha, float exponent) {
    StrandLook look = strand_look();
    vec2 width_fade = strand_width_and_fade(look, world_position, thickness);
    float level_weight = strand_level_weight(look, ivec2(gl_FragCoord.xy), strand_level);
    float alpha = base_color.a * strand_alpha * width_fade.y;
    if (alpha * level_weight <= 0.0) return vec4(0.0);
    if (frame.flags.x != 0u) {
        alpha *= line_coverage(width_fade.x);
    }
    alpha = strand_lod_opacity(alpha, exponent) * level_weight;
    // Fragments too faint to change an 8-bit pixel skip the shading.
    if (alpha < 0.5 / 255.0) return vec4(0.0);
    return vec4(strand_color(base_color.rgb, shading_cosines, light_visibility), alpha);
}
