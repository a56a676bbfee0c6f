// The per-pixel linked list: a head image, a node pool split into storage-buffer chunks
// (one binding may hold at most maxStorageBufferRange bytes: 128 MiB on lavapipe) and an
// atomic fragment counter. A node is PPLL_NODE_WORDS words: next index, depth, packed colour.
const uint PPLL_END = 0xffffffffu;

layout(set = 0, binding = BINDING_PPLL_HEADS, r32ui) uniform coherent uimage2D ppll_heads;
layout(set = 0, binding = BINDING_PPLL_COUNTER, std430) coherent buffer PpllCounter { uint ppll_counts[PPLL_COUNTER_SLOTS]; };
#define ppll_fragments ppll_counts[PPLL_COUNTER_FRAGMENTS]
#define raymarch_rays ppll_counts[PPLL_COUNTER_RAYMARCH_RAYS]
#define raymarch_samples ppll_counts[PPLL_COUNTER_RAYMARCH_SAMPLES]
#define ppll_unused ppll_counts[PPLL_COUNTER_UNUSED]
layout(set = 0, binding = BINDING_PPLL_CHUNK0 + 0, std430) coherent buffer PpllChunk0 { uint words[]; } chunk0;
layout(set = 0, binding = BINDING_PPLL_CHUNK0 + 1, std430) coherent buffer PpllChunk1 { uint words[]; } chunk1;
layout(set = 0, binding = BINDING_PPLL_CHUNK0 + 2, std430) coherent buffer PpllChunk2 { uint words[]; } chunk2;
layout(set = 0, binding = BINDING_PPLL_CHUNK0 + 3, std430) coherent buffer PpllChunk3 { uint words[]; } chunk3;
layout(set = 0, binding = BINDING_PPLL_CHUNK0 + 4, std430) coherent buffer PpllChunk4 { uint words[]; } chunk4;
layout(set = 0, binding = BINDING_PPLL_CHUNK0 + 5, std430) coherent buffer PpllChunk5 { uint words[]; } chunk5;
layout(set = 0, binding = BINDING_PPLL_CHUNK0 + 6, std430) coherent buffer PpllChunk6 { uint words[]; } chunk6;
layout(set = 0, binding = BINDING_PPLL_CHUNK0 + 7, std430) coherent buffer PpllChunk7 { uint words[]; } chunk7;
#if PPLL_MAX_CHUNKS != 8
#error "ppll.glsl declares 8 node chunks: update it with PPLL_MAX_CHUNKS"
#endif
#if PPLL_NODE_WORDS != 3
#error "ppll.glsl stores 3 words per node: update it with PPLL_NODE_WORDS"
#endif

// One chunk's three words at `at`; a macro because GLSL cannot index separate blocks.
#define PPLL_STORE(chunk_block) { chunk_block.words[at] = value.x; chunk_block.words[at + 1u] = value.y; chunk_block.words[at + 2u] = value.z; }
#define PPLL_LOAD(chunk_block) uvec3(chunk_block.words[at], chunk_block.words[at + 1u], chunk_block.words[at + 2u])

void ppll_store(uint node, uvec3 value) {
    uint chunk = node / frame.pool.x;
    uint at = (node - chunk * frame.pool.x) * uint(PPLL_NODE_WORDS);
    switch (chunk) {
        case 0u: PPLL_STORE(chunk0) break;
        case 1u: PPLL_STORE(chunk1) break;
        case 2u: PPLL_STORE(chunk2) break;
        case 3u: PPLL_STORE(chunk3) break;
        case 4u: PPLL_STORE(chunk4) break;
        case 5u: PPLL_STORE(chunk5) break;
        case 6u: PPLL_STORE(chunk6) break;
        default: PPLL_STORE(chunk7) break;
    }
}

// `chunk_nodes` is frame.pool.x, passed in so that a loop over a list loads it once (the
// frame block is a storage buffer, which a compiler reloads around coherent accesses).
uvec3 ppll_load(uint node, uint chunk_nodes) {
    uint chunk = node / chunk_nodes;
    uint at = (node - chunk * chunk_nodes) * uint(PPLL_NODE_WORDS);
    switch (chunk) {
        case 0u: return PPLL_LOAD(chunk0);
        case 1u: return PPLL_LOAD(chunk1);
        case 2u: return PPLL_LOAD(chunk2);
        case 3u: return PPLL_LOAD(chunk3);
        case 4u: return PPLL_LOAD(chunk4);
        case 5u: return PPLL_LOAD(chunk5);
        case 6u: return PPLL_LOAD(chunk6);
        default: return PPLL_LOAD(chunk7);
    }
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
