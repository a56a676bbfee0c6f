// The per-pixel linked list: a head image, a node pool split into storage-buffer chunks
// (one binding may hold at most maxStorageBufferRange bytes: 128 MiB on lavapipe) and an
// atomic fragment counter. A node is 12 bytes: next index, depth, packed colour.
#ifndef PPLL_SET
#define PPLL_SET 0
#endif
#ifndef PPLL_BINDING
#define PPLL_BINDING 5
#endif

const uint PPLL_END = 0xffffffffu;

layout(set = PPLL_SET, binding = PPLL_BINDING + 0, r32ui) uniform coherent uimage2D ppll_heads;
layout(set = PPLL_SET, binding = PPLL_BINDING + 1, std430) coherent buffer PpllCounter { uint ppll_fragments; };
layout(set = PPLL_SET, binding = PPLL_BINDING + 2, std430) coherent buffer PpllChunk0 { uint words[]; } chunk0;
layout(set = PPLL_SET, binding = PPLL_BINDING + 3, std430) coherent buffer PpllChunk1 { uint words[]; } chunk1;
layout(set = PPLL_SET, binding = PPLL_BINDING + 4, std430) coherent buffer PpllChunk2 { uint words[]; } chunk2;
layout(set = PPLL_SET, binding = PPLL_BINDING + 5, std430) coherent buffer PpllChunk3 { uint words[]; } chunk3;

void ppll_store(uint node, uvec3 value) {
    uint chunk = node / frame.pool.x;
    uint at = (node - chunk * frame.pool.x) * 3u;
    if (chunk == 0u) { chunk0.words[at] = value.x; chunk0.words[at + 1u] = value.y; chunk0.words[at + 2u] = value.z; }
    else if (chunk == 1u) { chunk1.words[at] = value.x; chunk1.words[at + 1u] = value.y; chunk1.words[at + 2u] = value.z; }
    else if (chunk == 2u) { chunk2.words[at] = value.x; chunk2.words[at + 1u] = value.y; chunk2.words[at + 2u] = value.z; }
    else { chunk3.words[at] = value.x; chunk3.words[at + 1u] = value.y; chunk3.words[at + 2u] = value.z; }
}

uvec3 ppll_load(uint node) {
    uint chunk = node / frame.pool.x;
    uint at = (node - chunk * frame.pool.x) * 3u;
    if (chunk == 0u) return uvec3(chunk0.words[at], chunk0.words[at + 1u], chunk0.words[at + 2u]);
    if (chunk == 1u) return uvec3(chunk1.words[at], chunk1.words[at + 1u], chunk1.words[at + 2u]);
    if (chunk == 2u) return uvec3(chunk2.words[at], chunk2.words[at + 1u], chunk2.words[at + 2u]);
    return uvec3(chunk3.words[at], chunk3.words[at + 1u], chunk3.words[at + 2u]);
}

// Colour is stored as sqrt(rgb) (a cheap perceptual encoding: dark hair keeps its
// precision in 8 bits) and alpha.
uint ppll_pack_color(vec4 c) {
    return packUnorm4x8(vec4(sqrt(max(c.rgb, vec3(0.0))), c.a));
}

vec4 ppll_unpack_color(uint packed) {
    vec4 c = unpackUnorm4x8(packed);
    return vec4(c.rgb * c.rgb, c.a);
}

// Append a fragment. Past the pool's capacity the fragment is only counted: the host sees
// the count, grows the pool and renders the frame again, so no delivered frame drops any.
void ppll_insert(ivec2 pixel, vec4 color, float depth) {
    uint node = atomicAdd(ppll_fragments, 1u);
    // `node < capacity`: the reference's check was off by one.
    if (node >= frame.flags.w) return;
    uint previous = imageAtomicExchange(ppll_heads, pixel, node);
    ppll_store(node, uvec3(previous, floatBitsToUint(depth), ppll_pack_color(color)));
}
