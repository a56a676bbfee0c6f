#version 460
// The line pipeline's vertex stage: one strand vertex (strand_vertex.glsl) per index.
#include "common/frame.glsl"
#include "common/color.glsl"

layout(set = 0, binding = BINDING_SHADOW_MAP) uniform sampler2D shadow_map;
#include "common/adsm.glsl"
#include "volume/sample_volume.glsl"
#include "common/instances.glsl"
#include "common/kajiya_kay.glsl"
#include "strand_surface.glsl"
#include "strand_vertex.glsl"
#include "common/strand_lod.glsl"

layout(location = 0) out vec3 world_position;
layout(location = 1) out vec3 world_tangent;
layout(location = 2) out vec4 base_color;
layout(location = 3) out float thickness;
layout(location = 4) out vec2 light_visibility;
layout(location = 5) flat out float strand_level;  // this instance's level of detail
layout(location = 6) flat out float lod_exponent;  // the level of detail's (frame.lod, common/strand_lod.glsl)
layout(location = 7) out vec2 shading_cosines;  // Kajiya-Kay's (strand_vertex.glsl)

void main() {
    vec4 instance = instances[gl_InstanceIndex];
    StrandVertex v = strand_vertex(gl_VertexIndex, instance);
    strand_level = instance.w;
    world_position = v.world;
    world_tangent = v.tangent;
    base_color = v.color;
    thickness = v.thickness;
    light_visibility = v.visibility;
    shading_cosines = v.cosines;
    lod_exponent = strand_lod_exponent(frame.lod.y, v.lod_factor);
    gl_Position = frame.view_proj * vec4(v.world, 1.0);
}
