#version 460
// Opaque strands (transparency off): depth-tested and written; coverage still
// anti-aliases through blending, without sorting.
#include "common/frame.glsl"
#include "strand_shading.glsl"

layout(location = 0) out vec4 out_color;

void main() {
    vec4 c = strand_fragment(1.0, 1.0);
    if (frame.flags.x == 0u) {
        out_color = vec4(c.rgb, 1.0);
    } else {
        if (c.a <= 0.0) discard;
        out_color = vec4(c.rgb * c.a, c.a);
    }
}
