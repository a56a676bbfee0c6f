#version 460
// Transparent strands: every covered fragment goes into the per-pixel linked list; the
// resolve pass sorts and blends them. Early tests keep occluded fragments out of the list.
layout(early_fragment_tests) in;

#include "common/frame.glsl"
#include "strand_shading.glsl"
#include "ppll/ppll.glsl"

void main() {
    // The hair alpha, raised where the level of detail draws a subset (the vertex stage's
    // exponent, from frame.lod and the strand's density).
    vec4 c = strand_fragment(frame.lod.x, lod_exponent);
    // Below one 8-bit step the fragment cannot change the image.
    if (c.a < 0.5 / 255.0) return;
    ppll_insert(ivec2(gl_FragCoord.xy), c, gl_FragCoord.z);
}
