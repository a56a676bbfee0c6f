#version 460
// Strands seen from the light, depth only: the first occluder per shadow-map texel.
#include "common/frame.glsl"
#include "common/instances.glsl"

#include "common/hair_data.glsl"

void main() {
    vec3 world = hair_position(uint(gl_VertexIndex)).xyz + instances[gl_InstanceIndex].xyz;
    gl_Position = frame.light_view_proj * vec4(world, 1.0);
}
