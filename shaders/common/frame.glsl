// Per-frame constants shared by every pass. The frame block and every number the shaders
// share with Rust (bindings, enum values, fixed-point scales) come from the generated
// "interface.glsl" (src/shader_interface.rs).
#include "interface.glsl"

// What a shaded point shows (the `shading` setting).
vec3 apply_shading_mode(vec3 kajiya_kay_color, float shadow, float ao) {
    int mode = int(frame.animation.w);
    if (mode == SHADE_OCCLUSION) return vec3(shadow * ao);
    if (mode == SHADE_SHADOWS) return vec3(shadow);
    if (mode == SHADE_AO) return vec3(ao);
    return kajiya_kay_color * shadow * ao;
}
