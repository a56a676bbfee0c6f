// What a strand fragment looks like: Kajiya-Kay colour, self-shadowing (from the vertex
// stage), and the line-coverage alpha. Shared by the opaque and the linked-list fragment shaders.
#include "common/kajiya_kay.glsl"
#include "common/instances.glsl"

layout(location = 0) in vec3 world_position;
layout(location = 1) in vec3 world_tangent;
layout(location = 2) in vec4 base_color;
layout(location = 3) in float thickness;
layout(location = 4) in vec2 light_visibility;  // shadow and AO, evaluated per vertex
layout(location = 5) flat in float strand_level;

// Fraction of this pixel covered by a line of `width` pixels through the projected strand
// centre: a box filter across the line, exact for thin (sub-pixel) and wide lines alike.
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
    float h = 0.5 * width;
    return clamp(min(d + 0.5, h) - max(d - 0.5, -h), 0.0, 1.0);
}

// Width on screen in pixels, and the opacity the tip fade leaves. In world mode the strand
// tapers instead of fading: its width is its thickness projected at this fragment's depth.
vec2 width_and_fade() {
    if (frame.widths.x > 0.5) {
        float depth = max(dot(world_position - frame.eye.xyz, frame.view_forward.xyz), 1e-6);
        return vec2(thickness / (depth * frame.widths.y), 1.0);
    }
    return vec2(frame.shading.y, thickness);
}

// Linear colour (rgb) and alpha (a, not premultiplied) of this strand fragment, for a strand
// of opacity `strand_alpha` before coverage and tip fade.
vec4 strand_fragment(float strand_alpha) {
    vec2 width_fade = width_and_fade();
    float alpha = base_color.a * strand_alpha * width_fade.y;
    // Hybrid: the strands fade out as the volume fades in (or give it the dithered pixels).
    if (frame.pool.y != 0u) {
        if (lod_dither_threshold(ivec2(gl_FragCoord.xy)) < strand_level) return vec4(0.0);
    } else {
        alpha *= 1.0 - strand_level;
    }
    if (frame.flags.x != 0u) {
        alpha *= line_coverage(width_fade.x);
    }
    // Fragments too faint to change an 8-bit pixel skip the shading.
    if (alpha < 0.5 / 255.0) return vec4(0.0);
    vec3 tangent = normalize(world_tangent);
    vec3 from_eye = normalize(world_position - frame.eye.xyz);
    vec3 color = kajiya_kay(base_color.rgb, frame.light_intensity.rgb, frame.shading.x,
                            tangent, frame.light_direction.xyz, from_eye);
    return vec4(apply_shading_mode(color, light_visibility.x, light_visibility.y), alpha);
}
