// Per-frame constants shared by every pass (matches `FrameUniforms` in src/render/uniforms.rs).
// A read-only storage buffer, not a uniform block: Mesa 22's lavapipe recompiles every shader
// whose control flow reads a uniform block each time its set is bound ("uniform inlining")
// and never frees the variants, which leaked about 1.4 MiB per frame.
layout(set = 0, binding = 0, std430) readonly buffer FrameUniforms {
    mat4 view_proj;
    mat4 light_view_proj;  // world -> light clip space (orthographic), depth 0..1
    vec4 eye;              // xyz camera position
    vec4 light_direction;  // xyz unit vector towards the light
    vec4 light_intensity;  // rgb specular intensity
    vec4 hair_tint;        // rgb override colour (sRGB); w = 1 to use it instead of the file's
    vec4 shading;          // x specular exponent, y strand width (px), z hair alpha, w 1 / base thickness
    vec4 viewport;         // width, height, 1/width, 1/height
    vec4 shadow;           // x map size, y occluders per unit of light depth, z kernel taps, w tap stride (texels)
    uvec4 flags;           // x antialiasing, y shadow mode (0 none, 1 adsm), z k-buffer size, w pool capacity
    uvec4 pool;            // x nodes per storage chunk, y hybrid switches by dither (1) or cross-fades (0)
    vec4 volume_origin;    // xyz min corner of the volume (world), w voxel size (world)
    uvec4 volume_size;     // xyz voxels, w occupancy cell size (voxels)
    vec4 raymarch;         // x isosurface, y step (voxels), z max steps, w shadow strands per voxel of full density
    vec4 ao;               // x radius (voxels), y clamp, z exponent, w enabled (1)
    uvec4 volume_flags;    // x skip empty space, y transmittance cache, z stop at the surface, w voxelize vertices (1) or segments (0)
    vec4 volume_color;     // rgb linear colour of the volume's surface
    vec4 animation;        // x time (s), y sway amplitude (world), z enabled, w shading mode
    vec4 voxel_scale;      // xyz 64 / voxel size: world offset -> 1/64-voxel fixed point
} frame;

const uint SHADOWS_NONE = 0u;
const uint SHADOWS_ADSM = 1u;
const uint SHADOWS_VOLUME = 2u;

// Shading modes (the reference's "Reflection Model"): what a shaded point shows.
const int SHADE_KAJIYA_KAY = 0;
const int SHADE_OCCLUSION = 1;  // white * shadow * AO
const int SHADE_SHADOWS = 2;    // white * shadow
const int SHADE_AO = 3;         // white * AO

vec3 apply_shading_mode(vec3 kajiya_kay_color, float shadow, float ao) {
    int mode = int(frame.animation.w);
    if (mode == SHADE_OCCLUSION) return vec3(shadow * ao);
    if (mode == SHADE_SHADOWS) return vec3(shadow);
    if (mode == SHADE_AO) return vec3(ao);
    return kajiya_kay_color * shadow * ao;
}
