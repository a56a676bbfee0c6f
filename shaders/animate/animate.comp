#version 460
#define FRAME_IN_PRIVATE_MEMORY
// Wind sway: every vertex moves from its rest position by a displacement that grows with
// the square of its distance along the strand (roots stay on the scalp) and varies in phase
// per strand. Tangents are recomputed from the moved neighbours, as preparation does.
layout(local_size_x = 64) in;
#include "common/frame.glsl"
#include "common/linear.glsl"

// Texel buffers (common/hair_data.glsl says why).
layout(set = 0, binding = BINDING_HAIR_POSITIONS, rgba32f) uniform writeonly imageBuffer positions;
// w holds the strand's density factor (hair/lod_order.rs), kept as it is.
layout(set = 0, binding = BINDING_HAIR_TANGENTS, rgba32f) uniform imageBuffer tangents;
layout(set = 0, binding = BINDING_REST_POSITIONS) uniform samplerBuffer rest;
layout(set = 0, binding = BINDING_STRAND_TABLE) uniform usamplerBuffer strand_of;  // first vertex, count
layout(push_constant) uniform Push { uint vertices; } push;

// Vertex v at rest (`at_rest`), moved.
vec3 moved(vec3 at_rest, uint v, uint first, uint count) {
    float s = float(v - first) / float(max(count - 1u, 1u));
    float phase = float(first) * 0.618034 * 6.2831853;
    float t = frame.animation.x;
    vec3 sway = vec3(sin(2.1 * t + phase), 0.0, 0.6 * cos(1.3 * t + 0.5 * phase));
    return at_rest + sway * (frame.animation.y * s * s);
}

vec3 moved(uint v, uint first, uint count) {
    return moved(texelFetch(rest, int(v)).xyz, v, first, count);
}

void main() {
    LOAD_FRAME
    uint v = linear_invocation();
    if (v >= push.vertices) return;
    uvec2 strand = texelFetch(strand_of, int(v)).xy;
    uint first = strand.x;
    uint last = strand.x + strand.y - 1u;
    vec4 at_rest = texelFetch(rest, int(v));
    vec3 p = moved(at_rest.xyz, v, first, strand.y);
    vec3 before = v > first ? moved(v - 1u, first, strand.y) : p;
    vec3 after = v < last ? moved(v + 1u, first, strand.y) : p;
    vec3 d = after - before;
    imageStore(positions, int(v), vec4(p, at_rest.w));
    if (dot(d, d) > 0.0) imageStore(tangents, int(v), vec4(normalize(d), imageLoad(tangents, int(v)).w));
}
