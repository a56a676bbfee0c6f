// Approximate deep shadow maps: the light through the strands between this point and the
// light, counted from the depth behind the first occluder (shadow.y strands per unit of light
// depth: derived from the strands by default, see render/crossings.rs), Gaussian filtered.
// Evaluated per vertex: shadows vary slowly along a strand, and a vertex is shaded once
// where its fragments would be shaded tens of times.
float adsm_visibility(vec3 world, float alpha) {
    vec4 light_clip = frame.light_view_proj * vec4(world, 1.0);
    vec2 uv = light_clip.xy * 0.5 + 0.5;
    float z = light_clip.z;
    int taps = int(frame.shadow.z);
    int half_taps = taps / 2;
    // The reference's sigma (kernel / 2 in integer arithmetic, over 2.4), with the
    // exponent's precedence fixed: exp(-(x^2 + y^2) / (2 sigma^2)).
    float sigma = max(float(half_taps) / 2.4, 1e-3);
    vec2 step_uv = vec2(frame.shadow.w / frame.shadow.x);
    // Each tap's light is one exp2 (its Gaussian weight, the first occluder's (1 - alpha)^first
    // and the Poisson term folded into one exponent): per vertex, the transcendentals were
    // most of the shadow's cost on a CPU driver.
    const float LOG2_E = 1.4426950;
    float weight_rate = LOG2_E / (2.0 * sigma * sigma);
    float log2_clear = log2(max(1.0 - alpha, 1e-30));
    float crossing_rate = alpha * frame.shadow.y * LOG2_E;
    float lod_gap = frame.lod.z;
    float texel_depth = 1.0 / frame.shadow.x;
    // Half the strands' width in the map (in light depth): a strand closer to the light than
    // that overlaps this point's own and is its layer, not one over it. With strands several
    // texels wide (far away in pixel mode) a fixed texel's ramp darkened the lit side.
    float half_line = 0.5 * frame.lod.w * texel_depth;
    float visibility = 0.0;
    // The Gaussian is separable: its weights sum to the square of one row's.
    float row_weight = 0.0;
    for (int x = -half_taps; x <= half_taps; ++x) {
        row_weight += exp2(-float(x * x) * weight_rate);
    }
    for (int y = -half_taps; y <= half_taps; ++y) {
        for (int x = -half_taps; x <= half_taps; ++x) {
            float occluder = textureLod(shadow_map, uv + vec2(x, y) * step_uv, 0.0).r;
            // A map of the level of detail's subset finds its first strand deeper than the
            // whole set would (frame.lod.z: the mean gap; 0 with every strand).
            if (occluder < 1.0) occluder -= lod_gap;
            // Depth bias: a tap d texels away on a lit surface tilted up to 45 degrees lies up
            // to d texels of depth in front and is still this point's own layer, not a strand
            // over it (one texel of depth is 1 / map size: the light box is as deep as wide).
            float bias = max(length(vec2(x, y)) * frame.shadow.w, 1.0) * texel_depth;
            float behind = z - occluder - bias;
            // Fractional counting: the first occluder counts in full only a further bias (or
            // half a strand) behind it, so depth noise at the surface darkens by a fraction,
            // not a strand.
            float first = clamp(behind / max(bias, half_line), 0.0, 1.0);
            // Behind it the strands are crossed at random, shadow.y per unit of depth on
            // average: a Poisson count, whose expected transmittance is exp(-alpha * mean)
            // (the volume's Beer-Lambert); the first occluder is certain.
            float exponent = first * log2_clear - crossing_rate * max(behind, 0.0) - float(x * x + y * y) * weight_rate;
            visibility += exp2(exponent);
        }
    }
    return visibility / (row_weight * row_weight);
}
