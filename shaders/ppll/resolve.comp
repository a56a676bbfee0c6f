#version 460
#define FRAME_IN_PRIVATE_MEMORY
// Resolve the per-pixel linked list: keep the nearest `k` fragments, sort them and blend
// them back to front over what the colour target holds; the fragments behind them are
// merged order-independently first. Everything is integer or sorted, so the result does not
// depend on the order in which the GPU appended the fragments.
//
// k is a specialization constant (render/resolve.rs builds one pipeline per k_buffer): with
// a constant size the k-buffer's loops unroll and its entries stay in registers, where a
// runtime size left them in memory, indexed per lane (on lavapipe the resolve took 1.3x as
// long that way).
layout(local_size_x = 8, local_size_y = 8) in;

#include "common/frame.glsl"
#include "ppll/ppll.glsl"

layout(set = 0, binding = BINDING_HAIR_COLOR_TARGET, rgba16f) uniform image2D color_target;  // premultiplied
layout(set = 0, binding = BINDING_COUNTERS, std430) buffer Counters { uint frame_counters[FRAME_COUNTER_SLOTS]; };
// The tile's corner (the whole view is one tile unless the list is rendered in tiles).
layout(push_constant) uniform Tile { uvec2 origin; } tile;

// Fixed-point scale of the tail's sums (premultiplied colour, alpha, -ln(1 - alpha)):
// integer sums are associative, and 64 bits hold any list the pool can.
const float TAIL_SCALE = 65536.0;

// A 64-bit sum as (low, high) words.
void add_fixed(inout uvec2 sum, float value) {
    uint carry;
    sum.x = uaddCarry(sum.x, uint(round(value * TAIL_SCALE)), carry);
    sum.y += carry;
}

float fixed_value(uvec2 sum) {
    return (float(sum.y) * 4294967296.0 + float(sum.x)) / TAIL_SCALE;
}

layout(constant_id = SPEC_K_BUFFER) const int K_BUFFER = 16;

// Strict order on (depth, packed colour): ties broken by colour make selection deterministic.
bool nearer(float da, uint ca, float db, uint cb) {
    return da < db || (da == db && ca < cb);
}

void main() {
    LOAD_FRAME
    ivec2 pixel = ivec2(gl_GlobalInvocationID.xy + tile.origin);
    if (gl_GlobalInvocationID.xy == uvec2(0)) {
        // Per tile: the largest tile's reserved nodes (what the pool must hold), the
        // fragments written and the raymarch sums.
        atomicMax(frame_counters[FRAME_COUNTER_NODES], ppll_fragments);
        atomicAdd(frame_counters[FRAME_COUNTER_FRAGMENTS], ppll_fragments - ppll_unused);
        atomicAdd(frame_counters[FRAME_COUNTER_RAYMARCH_RAYS], raymarch_rays);
        atomicAdd(frame_counters[FRAME_COUNTER_RAYMARCH_SAMPLES], raymarch_samples);
    }
    if (any(greaterThanEqual(gl_GlobalInvocationID.xy, uvec2(frame.viewport.xy)))) return;
    uint node = imageLoad(ppll_heads, pixel).r;
    if (node == PPLL_END) return;

    // The k nearest fragments so far, sorted near to far; empty entries lie at infinite depth,
    // behind any fragment.
    const float EMPTY = uintBitsToFloat(0x7f800000u);
    float k_depth[K_BUFFER];
    uint k_color[K_BUFFER];
    for (int i = 0; i < K_BUFFER; ++i) {
        k_depth[i] = EMPTY;
        k_color[i] = 0xffffffffu;
    }
    // Fragments behind the k nearest: premultiplied colour and alpha sums, and the sum of
    // their optical depths, all in fixed point.
    uvec2 tail_r = uvec2(0u), tail_g = uvec2(0u), tail_b = uvec2(0u);
    uvec2 tail_alpha = uvec2(0u);
    uvec2 tail_log = uvec2(0u);

    uint capacity = frame.flags.w;
    while (node != PPLL_END && node < capacity) {
        uvec3 n = ppll_load(node);
        node = n.x;
        float depth = uintBitsToFloat(n.y);
        uint color = n.z;
        // Most fragments of a deep list lie behind the farthest kept one: one comparison.
        if (nearer(depth, color, k_depth[K_BUFFER - 1], k_color[K_BUFFER - 1])) {
            // Insert in order, the same steps on every lane: each entry the fragment is
            // nearer than moves one back, and the farthest falls out (into the tail).
            for (int i = 0; i < K_BUFFER; ++i) {
                bool before = nearer(depth, color, k_depth[i], k_color[i]);
                float d = k_depth[i];
                uint c = k_color[i];
                k_depth[i] = before ? depth : d;
                k_color[i] = before ? color : c;
                depth = before ? d : depth;
                color = before ? c : color;
            }
            if (depth == EMPTY) continue;
        }
        vec4 c = ppll_unpack_color(color);
        add_fixed(tail_r, c.r * c.a);
        add_fixed(tail_g, c.g * c.a);
        add_fixed(tail_b, c.b * c.a);
        add_fixed(tail_alpha, c.a);
        // An opaque fragment counts as nearly so: its optical depth stays finite.
        add_fixed(tail_log, -log(1.0 - min(c.a, 254.0 / 255.0)));
    }

    vec4 result = imageLoad(color_target, pixel);
    if (tail_alpha != uvec2(0u)) {
        // Weighted average colour, with the tail's total opacity 1 - prod(1 - alpha_i).
        float opacity = 1.0 - exp(-fixed_value(tail_log));
        vec3 average = vec3(fixed_value(tail_r), fixed_value(tail_g), fixed_value(tail_b)) / fixed_value(tail_alpha);
        result = vec4(average * opacity, opacity) + result * (1.0 - opacity);
    }
    // Back to front over what lies behind.
    for (int i = K_BUFFER - 1; i >= 0; --i) {
        if (k_depth[i] == EMPTY) continue;
        vec4 c = ppll_unpack_color(k_color[i]);
        result = vec4(c.rgb * c.a, c.a) + result * (1.0 - c.a);
    }
    imageStore(color_target, pixel, result);
}
