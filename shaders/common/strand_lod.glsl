// One drawn strand's opacity under the strand level of detail (render/strand_lod.rs,
// hair/lod_order.rs): a strand whose pixels hold `density_factor` times the hair's mean
// layers is kept with probability r = clamp(target / density_factor, 1 / MIN_DIVISOR, 1),
// and stands for the 1 / r strands it was drawn from. Each of its fragments is raised by the
// exponent 1 / r: n r fragments of 1 - (1 - a)^(1 / r) pass what n of opacity a would, where
// a is all that the strand covers of the pixel (its alpha times its coverage and tip fade).
// Raising the alpha alone and scaling it by the coverage after let a partly covered pixel
// (most of an anti-aliased band) through: 1 - r a' c, not (1 - a c)^(1 / r).
float strand_lod_kept(float target, float density_factor) {
    return clamp(target / max(density_factor, 1e-3), 1.0 / float(STRAND_LOD_MIN_DIVISOR), 1.0);
}

float strand_lod_exponent(float target, float density_factor) {
    return 1.0 / strand_lod_kept(target, density_factor);
}

float strand_lod_opacity(float opacity, float exponent) {
    // Exactly the fragment's opacity where every strand is kept (the power's rounding would
    // shift it).
    if (exponent <= 1.0) return opacity;
    // One exp2 and one log2 (pow measured slower per fragment on a CPU driver); log2(0) is
    // -inf, and exp2(-inf) the 0 an opaque fragment passes.
    return 1.0 - exp2(exponent * log2(max(1.0 - opacity, 0.0)));
}
