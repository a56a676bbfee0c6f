#version 460
// The volume's box, 36 vertices from gl_VertexIndex (no buffers). The pipeline culls front
// faces, so every covered pixel gets one fragment, from outside the box or inside it.
#include "common/frame.glsl"
#include "common/instances.glsl"

layout(location = 0) out vec3 world_position;
layout(location = 1) flat out vec4 instance;  // offset, level

const int FACES[36] = int[36](
    0, 2, 1, 1, 2, 3,   4, 5, 6, 5, 7, 6,   0, 1, 4, 1, 5, 4,
    2, 6, 3, 3, 6, 7,   0, 4, 2, 2, 4, 6,   1, 3, 5, 3, 7, 5);

void main() {
    int corner = FACES[gl_VertexIndex];
    vec3 unit = vec3(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
    vec3 extent = frame.volume_origin.w * vec3(frame.volume_size.xyz);
    instance = instances[gl_InstanceIndex];
    world_position = frame.volume_origin.xyz + unit * extent + instance.xyz;
    gl_Position = frame.view_proj * vec4(world_position, 1.0);
    // The box's corners reach past the camera's far plane (it frames the hair's bounding
    // sphere); clipped there, a back face would leave pixels with no ray. Keep them on the far
    // plane: depth is not tested here, and the interpolation (by w) is unchanged.
    if (gl_Position.w > 0.0) gl_Position.z = min(gl_Position.z, gl_Position.w);
}
