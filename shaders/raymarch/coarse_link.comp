#version 460
#define FRAME_IN_PRIVATE_MEMORY
// Links one copy marched coarse (raymarch_coarse.frag) into the per-pixel linked list: at
// each view pixel of its rect, the coarse colour upsampled bilinearly between the four
// nearest texels (as the composite upsamples the direct path's: a pixel's centre lies at the
// same fraction of both images), at the depth of those texels weighted by the light each
// stops, so it sorts with strands and other copies where the texels it blends lie.
//
// Reads: frame uniforms, coarse colour and depth. Writes: the linked list.
layout(local_size_x = 8, local_size_y = 8) in;

#include "common/frame.glsl"
#include "ppll/ppll.glsl"

layout(set = 0, binding = BINDING_COARSE_RAYMARCH, rgba16f) uniform readonly image2D coarse_raymarch;  // premultiplied
layout(set = 0, binding = BINDING_COARSE_RAYMARCH_DEPTH, r32f) uniform readonly image2D coarse_depth;

// The view pixels linked: [xy, zw).
layout(push_constant) uniform LinkPush { ivec4 rect; } link;

void main() {
    LOAD_FRAME
    ivec2 p = ivec2(gl_GlobalInvocationID.xy) + link.rect.xy;
    if (any(greaterThanEqual(p, link.rect.zw))) return;
    ivec2 coarse_size = imageSize(coarse_raymarch);
    vec2 at = (vec2(p) + 0.5) / vec2(frame.viewport.xy) * vec2(coarse_size) - 0.5;
    ivec2 lo = ivec2(floor(at));
    vec2 f = at - vec2(lo);
    ivec2 hi = min(lo + 1, coarse_size - 1);
    lo = max(lo, ivec2(0));
    ivec2 texels[4] = ivec2[4](lo, ivec2(hi.x, lo.y), ivec2(lo.x, hi.y), hi);
    float weights[4] = float[4]((1.0 - f.x) * (1.0 - f.y), f.x * (1.0 - f.y), (1.0 - f.x) * f.y, f.x * f.y);
    vec4 color = vec4(0.0);
    float depth = 0.0;
    for (int i = 0; i < 4; ++i) {
        vec4 c = imageLoad(coarse_raymarch, texels[i]);
        color += weights[i] * c;
        depth += weights[i] * c.a * imageLoad(coarse_depth, texels[i]).r;
    }
    if (color.a < 0.5 / 255.0) return;
    ppll_insert(p, vec4(color.rgb / color.a, color.a), depth / color.a);
}
