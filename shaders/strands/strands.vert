#version 460
// Strand vertices are pulled from storage buffers so that compute passes (animation,
// voxelization) read and write the very same data.
#include "common/frame.glsl"
#include "common/color.glsl"

layout(set = 0, binding = BINDING_SHADOW_MAP) uniform sampler2D shadow_map;
#include "common/adsm.glsl"
#include "volume/sample_volume.glsl"
#include "common/instances.glsl"

layout(set = 0, binding = BINDING_HAIR_POSITIONS, std430) readonly buffer Positions { vec4 positions[]; };  // xyz, w thickness
layout(set = 0, binding = BINDING_HAIR_TANGENTS, std430) readonly buffer Tangents { vec4 tangents[]; };
layout(set = 0, binding = BINDING_HAIR_COLORS, std430) readonly buffer Colors { uint colors[]; };        // RGBA8, sRGB rgb

layout(location = 0) out vec3 world_position;
layout(location = 1) out vec3 world_tangent;
layout(location = 2) out vec4 base_color;   // linear rgb, alpha = 1 - transparency
// Pixel widths: relative to the style's base thickness (the tip fade). World widths: the
// strand's width in world units (thickness × thickness_scale).
layout(location = 3) out float thickness;
layout(location = 4) out vec2 light_visibility;  // x shadow, y ambient occlusion
layout(location = 5) flat out float strand_level;  // this instance's level of detail

void main() {
    vec4 p = positions[gl_VertexIndex];
    vec4 packed = unpackUnorm4x8(colors[gl_VertexIndex]);
    vec3 srgb = frame.hair_tint.w > 0.5 ? frame.hair_tint.rgb : packed.rgb;
    vec4 instance = instances[gl_InstanceIndex];
    vec3 world = p.xyz + instance.xyz;
    strand_level = instance.w;
    world_position = world;
    world_tangent = tangents[gl_VertexIndex].xyz;
    base_color = vec4(srgb_to_linear(srgb), packed.a);
    thickness = frame.widths.x > 0.5 ? p.w * frame.widths.z * frame.shading.w : min(p.w * frame.shading.w, 1.0);
    // Shadows and occlusion per vertex: they vary slowly along a strand.
    light_visibility = vec2(1.0);
    if (frame.flags.y == SHADOWS_ADSM) {
        light_visibility.x = adsm_visibility(world, frame.shading.z);
    } else if (frame.flags.y == SHADOWS_VOLUME) {
        light_visibility.x = volume_visibility(p.xyz, instance.xyz);
    }
    if (frame.ao.y > 0.5) {
        light_visibility.y = volume_ambient_occlusion(p.xyz, instance.xyz);
    }
    // The volume lies in the style's own space: it is sampled at the untranslated point.
    gl_Position = frame.view_proj * vec4(world, 1.0);
}
