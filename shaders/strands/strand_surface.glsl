// What a strand looks like at one pixel, from explicit inputs: shared by the line pipeline's
// fragment shaders (strand_shading.glsl, from its varyings) and the compute rasterizer.
// Needs common/frame.glsl, common/kajiya_kay.glsl and common/instances.glsl.

// Fraction of a pixel covered by a line of `width` pixels whose centre passes `d` pixels from
// the pixel's centre: a box filter across the line, exact for thin (sub-pixel) and wide lines.
float box_coverage(float d, float width) {
    float h = 0.5 * width;
    return clamp(min(d + 0.5, h) - max(d - 0.5, -h), 0.0, 1.0);
}

// The frame constants a strand pixel's look reads, in the form it uses them (the width mode
// decided once per segment, not per pixel).
struct StrandLook {
    vec3 eye;
    vec3 forward;
    // x: 1 in world widths (y: the projection's depth scale), 0 in pixel widths (y: the width).
    vec2 widths;
    bool dither;
};

StrandLook strand_look() {
    StrandLook look;
    look.eye = frame.eye.xyz;
    look.forward = frame.view_forward.xyz;
    look.widths = frame.widths.x > 0.5 ? vec2(1.0, frame.widths.y) : vec2(0.0, frame.shading.y);
    look.dither = frame.pool.y != 0u;
    return look;
}

// Width on screen in pixels, and the opacity the tip fade leaves. In world mode the strand
// tapers instead of fading: its width is its thickness projected at the point's depth.
vec2 strand_width_and_fade(StrandLook look, vec3 world, float thickness) {
    if (look.widths.x > 0.5) {
        float depth = max(dot(world - look.eye, look.forward), 1e-6);
        return vec2(thickness / (depth * look.widths.y), 1.0);
    }
    return vec2(look.widths.y, thickness);
}

// The hybrid's share of the strands at this pixel for a copy at `level` (0 strands .. 1
// volume): they fade out as the volume fades in, or give it the dithered pixels.
float strand_level_weight(StrandLook look, ivec2 pixel, float level) {
    if (look.dither) {
        return lod_dither_threshold(pixel) < level ? 0.0 : 1.0;
    }
    return 1.0 - level;
}

// The Kajiya-Kay cosines of a strand vertex (common/kajiya_kay.glsl), which the rasterizers
// interpolate along its segments.
vec2 strand_cosines(vec3 tangent, vec3 world) {
    return kajiya_kay_cosines(normalize(tangent), frame.light_direction.xyz, normalize(world - frame.eye.xyz));
}

// Linear colour of a strand point from its interpolated cosines: Kajiya-Kay under its shadow
// and AO, or what the shading mode shows instead.
vec3 strand_color(vec3 base_rgb, vec2 cosines, vec2 visibility) {
    vec3 color = kajiya_kay_from_cosines(base_rgb, frame.light_intensity.rgb, frame.shading.x, cosines);
    return apply_shading_mode(color, visibility.x, visibility.y);
}
