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

// How much nearer the eye the strands a kept one stands for lie, on average (world units;
// render/strand_lod.rs: StrandLod::depth_gap): where `crossings_per_depth` × density_factor
// strands lie per unit depth, the kept share r of them lies 1 / r times as far apart, and
// the ones a kept strand stands for lie between it and the kept one in front: half the
// extra gap (1 / r - 1) / density nearer. Its shadow and occlusion are taken there.
float strand_lod_depth_gap(float target, float density_factor, float crossings_per_depth) {
    float kept = strand_lod_kept(target, density_factor);
    float per_depth = crossings_per_depth * max(density_factor, 1e-3);
    if (kept >= 1.0 || per_depth <= 0.0) return 0.0;
    return 0.5 * (1.0 / kept - 1.0) / per_depth;
}
