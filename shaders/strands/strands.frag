#version 460
#include "common/frame.glsl"
#include "common/kajiya_kay.glsl"

layout(location = 0) in vec3 world_position;
layout(location = 1) in vec3 world_tangent;
layout(location = 2) in vec4 base_color;

layout(location = 0) out vec4 out_color;

void main() {
    // Interpolated unit tangents shorten between vertices; renormalise for shading.
    vec3 tangent = normalize(world_tangent);
    vec3 from_eye = normalize(world_position - frame.eye.xyz);
    vec3 shaded = kajiya_kay(base_color.rgb, frame.light_intensity.rgb, frame.shading.x,
                             tangent, frame.light_direction.xyz, from_eye);
    out_color = vec4(shaded, 1.0);
}
