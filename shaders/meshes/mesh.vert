#version 460
// Opaque meshes seen from the eye. Vertices are pulled from storage buffers (one merged
// buffer for every mesh of the scene); each instance of the crowd moves them.
#include "common/frame.glsl"
#include "common/instances.glsl"

layout(set = 0, binding = BINDING_MESH_POSITIONS, std430) readonly buffer Positions { vec4 positions[]; };  // xyz
layout(set = 0, binding = BINDING_MESH_NORMALS, std430) readonly buffer Normals { vec4 normals[]; };      // xyz unit
layout(set = 0, binding = BINDING_MESH_ALBEDO, std430) readonly buffer Albedo { vec4 albedo[]; };        // linear rgb

layout(location = 0) out vec3 world_position;
layout(location = 1) out vec3 world_normal;
layout(location = 2) out vec3 surface_albedo;

void main() {
    vec3 world = positions[gl_VertexIndex].xyz + instances[gl_InstanceIndex].xyz;
    world_position = world;
    world_normal = normals[gl_VertexIndex].xyz;
    surface_albedo = albedo[gl_VertexIndex].rgb;
    gl_Position = frame.view_proj * vec4(world, 1.0);
}
