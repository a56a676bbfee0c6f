#version 460
// Lambert with an ambient floor, shadowed by the hair (and the meshes) through the same
// approximate deep shadow map the strands use.
#include "common/frame.glsl"

layout(set = 0, binding = BINDING_SHADOW_MAP) uniform sampler2D shadow_map;
#include "common/adsm.glsl"

layout(location = 0) in vec3 world_position;
layout(location = 1) in vec3 world_normal;
layout(location = 2) in vec3 surface_albedo;
layout(location = 0) out vec4 out_color;

// Light that reaches every point (the sky): keeps shadowed sides readable.
const float AMBIENT = 0.18;

void main() {
    vec3 n = normalize(world_normal);
    // Two-sided: an open mesh seen from behind is lit like its front.
    if (!gl_FrontFacing) n = -n;
    vec3 to_light = frame.light_direction.xyz;
    float lambert = max(dot(n, to_light), 0.0);
    float shadow = 1.0;
    if (frame.flags.y != SHADOWS_NONE && lambert > 0.0) {
        // The mesh is in the map itself: lift the lookup off the surface along the normal by
        // the filter's reach plus one texel, so that no tap lands on the mesh in front of the
        // lifted point, whatever the angle to the light (the reach s on a plane at angle t to
        // the light rises s sin(t) toward it, never more than s).
        mat4 m = frame.light_view_proj;
        float texel = 2.0 / (frame.shadow.x * length(vec3(m[0][0], m[1][0], m[2][0])));
        float reach_texels = frame.shadow.w * float(int(frame.shadow.z) / 2) + 1.0;
        shadow = adsm_visibility(world_position + n * texel * reach_texels, frame.shading.z);
    }
    vec3 color = surface_albedo * (AMBIENT + (1.0 - AMBIENT) * lambert * shadow);
    // The debug shading modes show the shadow term alone; the normal mode has it in `color`.
    bool debug_mode = int(frame.animation.w) != SHADE_KAJIYA_KAY;
    out_color = vec4(debug_mode ? apply_shading_mode(color, shadow, 1.0) : color, 1.0);
}
