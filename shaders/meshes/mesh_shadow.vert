#version 460
// Meshes seen from the light, depth only, into the hair's shadow map: the head blocks the
// light for the strands behind it.
#include "common/frame.glsl"
#include "common/instances.glsl"

layout(set = 0, binding = BINDING_MESH_POSITIONS, std430) readonly buffer Positions { vec4 positions[]; };

void main() {
    vec3 world = positions[gl_VertexIndex].xyz + instances[gl_InstanceIndex].xyz;
    gl_Position = frame.light_view_proj * vec4(world, 1.0);
}
