#version 460
#define FRAME_IN_PRIVATE_MEMORY
// The raymarcher's direct output (march.glsl): with one raymarched copy and no strands in the
// frame there is nothing to sort, so the result is blended (premultiplied, over) into the
// colour target and the frame skips the linked list's clear and resolve.
layout(early_fragment_tests) in;

#include "raymarch/march.glsl"
layout(set = 0, binding = BINDING_COUNTERS, std430) buffer Counters { uint frame_counters[FRAME_COUNTER_SLOTS]; };

layout(location = 0) out vec4 out_color;

void main() {
    LOAD_FRAME
    Marched m = march_ray();
    atomicAdd(frame_counters[FRAME_COUNTER_RAYMARCH_RAYS], 1u);
    atomicAdd(frame_counters[FRAME_COUNTER_RAYMARCH_SAMPLES], uint(m.samples));
    if (m.coverage < 0.5 / 255.0) discard;
    out_color = vec4(m.color / m.alpha * m.coverage, m.coverage);
}
