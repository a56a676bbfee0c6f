// Approximate deep shadow maps: visibility (1 - alpha)^n with n the strands between this
// point and the light, estimated from the depth behind the first occluder, Gaussian filtered.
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
    float visibility = 0.0;
    float weights = 0.0;
    for (int y = -half_taps; y <= half_taps; ++y) {
        for (int x = -half_taps; x <= half_taps; ++x) {
            float w = exp(-float(x * x + y * y) / (2.0 * sigma * sigma));
            float occluder = textureLod(shadow_map, uv + vec2(x, y) * step_uv, 0.0).r;
            float behind = max(z - occluder, 0.0);
            float strands = behind * frame.shadow.y + (behind > 1e-5 ? 1.0 : 0.0);
            visibility += w * pow(1.0 - alpha, strands);
            weights += w;
        }
    }
    return visibility / weights;
}
