// Per-frame constants shared by every pass (matches `FrameUniforms` in src/render/uniforms.rs).
layout(set = 0, binding = 0, std140) uniform FrameUniforms {
    mat4 view_proj;
    vec4 eye;              // xyz camera position
    vec4 light_direction;  // xyz unit vector towards the light
    vec4 light_intensity;  // rgb specular intensity
    vec4 hair_tint;        // rgb override colour (sRGB); w = 1 to use it instead of the file's
    vec4 shading;          // x specular exponent, y strand width (px), z hair alpha
    vec4 viewport;         // width, height, 1/width, 1/height
} frame;
