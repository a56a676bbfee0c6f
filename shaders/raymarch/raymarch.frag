#version 460
#define FRAME_IN_PRIVATE_MEMORY
// The raymarcher's linked-list output (march.glsl): the result (colour, 1 - transmittance)
// goes into the linked list at the depth where half the light is stopped, so it sorts with
// strands and with other raymarched copies.
layout(early_fragment_tests) in;

#include "raymarch/march.glsl"
#include "ppll/ppll.glsl"

void main() {
    LOAD_FRAME
    Marched m = march_ray();
    atomicAdd(raymarch_rays, 1u);
    atomicAdd(raymarch_samples, uint(m.samples));
    if (m.coverage < 0.5 / 255.0) discard;
    ppll_insert(ivec2(gl_FragCoord.xy), vec4(m.color / m.alpha, m.coverage), m.depth);
}
