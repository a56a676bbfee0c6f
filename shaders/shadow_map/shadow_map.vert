#version 460
// Strands seen from the light, depth only: the first occluder per shadow-map texel. The lines
// are as wide as the strands (render/shadow_map.rs); each point passes its share of a full
// strand's opacity on to the fragment shader.
#include "common/frame.glsl"
#include "common/instances.glsl"

#include "common/hair_data.glsl"

// Colour alpha × thickness over the style's thickest: the fraction of the line's texels the
// strand really stops (the tip fade in pixel mode, the taper in world mode).
layout(location = 0) out float coverage;
// The segment (its first point, the provoking vertex) and copy, to seed its coins.
layout(location = 1) flat out uint segment_seed;

void main() {
    uint point = uint(gl_VertexIndex);
    vec4 position = hair_position(point);
    vec3 world = position.xyz + instances[gl_InstanceIndex].xyz;
    coverage = unpackUnorm4x8(hair_color(point)).a * min(position.w * frame.shading.w, 1.0);
    segment_seed = point ^ (uint(gl_InstanceIndex) << 24);
    gl_Position = frame.light_view_proj * vec4(world, 1.0);
}
