#version 460
#define FRAME_IN_PRIVATE_MEMORY
// The raymarcher's coarse output for the linked list (march.glsl): one copy at a time, one ray
// per COARSE_SCALE² view pixels (render/raymarch_scale.rs) into the coarse targets, its
// premultiplied colour and the depth where half its light is stopped; coarse_link.comp then
// links the upsampled result at each of the copy's pixels. The box is drawn with its front
// faces culled, so each coarse texel gets at most one fragment: nothing to blend.
layout(early_fragment_tests) in;

#include "raymarch/march.glsl"
#include "ppll/ppll.glsl"

layout(location = 0) out vec4 out_color;
layout(location = 1) out float out_depth;

void main() {
    LOAD_FRAME
    Marched m = march_ray();
    atomicAdd(raymarch_rays, 1u);
    atomicAdd(raymarch_samples, uint(m.samples));
    if (m.coverage < 0.5 / 255.0) discard;
    out_color = vec4(m.color / m.alpha * m.coverage, m.coverage);
    out_depth = m.depth;
}
