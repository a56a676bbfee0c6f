#version 460
// Strands seen from the light, depth only: the first occluder per shadow-map texel.
#include "common/frame.glsl"
#include "common/instances.glsl"

layout(set = 0, binding = BINDING_HAIR_POSITIONS, std430) readonly buffer Positions { vec4 positions[]; };

void main() {
    vec3 world = positions[gl_VertexIndex].xyz + instances[gl_InstanceIndex].xyz;
    gl_Position = frame.light_view_proj * vec4(world, 1.0);
}
