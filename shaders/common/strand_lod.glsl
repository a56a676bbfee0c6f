// One drawn strand's opacity under the strand level of detail (render/strand_lod.rs,
// hair/lod_order.rs): a strand whose pixels hold `density_factor` times the hair's mean
// layers is kept with probability r = clamp(target / density_factor, 1 / MIN_DIVISOR, 1),
// and stands for the 1 / r strands it was drawn from: n r layers of 1 - (1 - alpha)^(1 / r)
// pass what n layers of alpha would.
float strand_lod_kept(float target, float density_factor) {
    return clamp(target / max(density_factor, 1e-3), 1.0 / float(STRAND_LOD_MIN_DIVISOR), 1.0);
}

float strand_lod_alpha(float alpha, float target, float density_factor) {
    float kept = strand_lod_kept(target, density_factor);
    // Exactly the hair alpha where every strand is kept (pow's rounding would shift it).
    if (kept >= 1.0) return alpha;
    return 1.0 - pow(max(1.0 - alpha, 0.0), 1.0 / kept);
}

