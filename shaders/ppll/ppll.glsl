// The per-pixel linked list: a head image, a node pool and an atomic fragment counter. A
// node is one rgba32ui texel of the pool image (src/shader_interface.rs, PPLL_NODE_WORDS,
// says why an image): next index, depth, packed colour, unused.
const uint PPLL_END = 0xffffffffu;

layout(set = 0, binding = BINDING_PPLL_HEADS, r32ui) uniform coherent uimage2D ppll_heads;
layout(set = 0, binding = BINDING_PPLL_COUNTER, std430) coherent buffer PpllCounter { uint ppll_counts[PPLL_COUNTER_SLOTS]; };
#define ppll_fragments ppll_counts[PPLL_COUNTER_FRAGMENTS]
#define raymarch_rays ppll_counts[PPLL_COUNTER_RAYMARCH_RAYS]
#define raymarch_samples ppll_counts[PPLL_COUNTER_RAYMARCH_SAMPLES]
#define ppll_unused ppll_counts[PPLL_COUNTER_UNUSED]
layout(set = 0, binding = BINDING_PPLL_NODES, rgba32ui) uniform coherent uimage2D ppll_nodes;
#if PPLL_NODE_WORDS != 4
#error "ppll.glsl stores a node as one rgba32ui texel: update it with PPLL_NODE_WORDS"
#endif

ivec2 ppll_texel(uint node) {
    return ivec2(node & ((1u << PPLL_NODES_ROW_SHIFT) - 1u), node >> PPLL_NODES_ROW_SHIFT);
}

void ppll_store(uint node, uvec3 value) {
    imageStore(ppll_nodes, ppll_texel(node), uvec4(value, 0u));
}

uvec3 ppll_load(uint node) {
    return imageLoad(ppll_nodes, ppll_texel(node)).xyz;
}

// Colour and alpha are stored as their square roots in 8 bits each: dark hair keeps its
// precision, and so does a faint fragment (alpha x coverage of a thin strand at a low hair
// alpha is often below 1/255, which a linear 8-bit alpha rounds to nothing; hundreds of such
// fragments behind the k nearest then lost most of their light).
uint ppll_pack_color(vec4 c) {
    return packUnorm4x8(sqrt(clamp(c, vec4(0.0), vec4(1.0))));
}

vec4 ppll_unpack_color(uint packed) {
    vec4 c = unpackUnorm4x8(packed);
    return c * c;
}

// Link node `node` (already counted in ppll_fragments) in at the head of `pixel`'s list.
void ppll_insert_at(uint node, ivec2 pixel, vec4 color, float depth) {
    // `node < capacity`: the reference's check was off by one.
    if (node >= frame.flags.w) return;
    uint previous = imageAtomicExchange(ppll_heads, pixel, node);
    ppll_store(node, uvec3(previous, floatBitsToUint(depth), ppll_pack_color(color)));
}

// Append a fragment. Past the pool's capacity the fragment is only counted: the host sees
// the count, grows the pool and renders the frame again, so no delivered frame drops any.
void ppll_insert(ivec2 pixel, vec4 color, float depth) {
    ppll_insert_at(atomicAdd(ppll_fragments, 1u), pixel, color, depth);
}
