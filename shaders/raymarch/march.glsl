// The march shared by the raymarcher's two outputs (raymarch.frag: into the linked list,
// sorted with strands; raymarch_direct.frag: blended straight into the colour target when
// the frame has nothing to sort). The hair volume from the eye as a participating medium: at
// each sample the strands' optical depth (sample_volume.glsl) gives the light the step stops,
// shaded with Kajiya-Kay averaged over the strands' directions there, times the shadow (the
// strands' own model: ADSM or the volume's transmittance) and the volume's AO; front to back
// until nothing gets through.
#include "common/frame.glsl"
#include "common/kajiya_kay.glsl"
#include "volume/sample_volume.glsl"
#include "volume/hair_lobes.glsl"
#include "common/instances.glsl"
layout(set = 0, binding = BINDING_SHADOW_MAP) uniform sampler2D shadow_map;
#include "common/adsm.glsl"
layout(set = 0, binding = BINDING_OCCUPANCY) uniform usampler3D occupancy;
layout(set = 0, binding = BINDING_SCENE_DEPTH) uniform sampler2D scene_depth;

layout(location = 0) in vec3 world_position;
layout(location = 1) flat in vec4 instance;

vec2 box_hit(vec3 origin, vec3 dir, vec3 lo, vec3 hi) {
    vec3 inv = 1.0 / dir;
    vec3 t0 = (lo - origin) * inv;
    vec3 t1 = (hi - origin) * inv;
    vec3 near = min(t0, t1);
    vec3 far = max(t0, t1);
    return vec2(max(max(near.x, near.y), near.z), min(min(far.x, far.y), far.z));
}

// The march runs in the style's own space; `offset` places this instance in the world.
vec3 offset;

float projected_depth(vec3 local) {
    vec4 clip = frame.view_proj * vec4(local + offset, 1.0);
    return clip.z / clip.w;
}

// Where, in voxels from the sample, the strands it sees lie on average: the filtered density
// at p is the strands' length weighted by the filter around p, whose centroid sits
// sigma^2 * grad(rho) / rho from p (sigma^2 the filter's variance per axis: a box splat, 1/12,
// read through a trilinear tent, 1/6).
vec3 strand_mass_offset(vec3 uvw, float density) {
    vec3 texel = 1.0 / vec3(frame.volume_size.xyz);
    vec3 grad = vec3(density_at(uvw + vec3(texel.x, 0, 0)) - density_at(uvw - vec3(texel.x, 0, 0)),
                     density_at(uvw + vec3(0, texel.y, 0)) - density_at(uvw - vec3(0, texel.y, 0)),
                     density_at(uvw + vec3(0, 0, texel.z)) - density_at(uvw - vec3(0, 0, texel.z))) * 0.5;
    vec3 shift = 0.25 * grad / density;
    float len = length(shift);
    return len > 1.0 ? shift / len : shift;
}

// One ray through this fragment's pixel (it discards where the ray misses the box or the
// dither leaves the pixel to the strands); the caller counts it, then drops what stops no light.
struct Marched {
    vec3 color;      // premultiplied by the light the hair stops
    float alpha;     // 1 - transmittance
    float coverage;  // alpha times the level of detail's weight
    float depth;     // where half the light is stopped (or the last sample)
    int samples;
};

Marched march_ray() {
    vec3 size = vec3(frame.volume_size.xyz);
    float voxel = frame.volume_origin.w;
    offset = instance.xyz;
    float level = instance.w;
    bool dithered = frame.pool.y != 0u;
    if (dithered && lod_dither_threshold(ivec2(gl_FragCoord.xy)) >= level) discard;
    vec3 eye = frame.eye.xyz - offset;
    vec3 dir = normalize(world_position - frame.eye.xyz);
    vec2 hit = box_hit(eye, dir, frame.volume_origin.xyz, frame.volume_origin.xyz + size * voxel);
    float t_start = max(hit.x, 0.0);
    if (hit.y <= t_start) discard;

    // Samples sit on one lattice t_k = t_start + k * step whatever is skipped, so skipping
    // empty space and stopping early leave the result unchanged.
    // A ray shorter than one step still takes one (in its middle): coarse step counts thin
    // the samples out, they never lose the hair.
    float step_world = min(frame.raymarch.x * voxel, hit.y - t_start);
    float step_voxels = step_world / voxel;
    int max_steps = int(frame.raymarch.y);
    bool lobes = frame.raymarch.z > 0.5;
    float opaque_depth = texelFetch(scene_depth, ivec2(gl_FragCoord.xy), 0).r;
    int cell = int(frame.volume_size.w);
    ivec3 cells = (ivec3(frame.volume_size.xyz) + cell - 1) / cell;
    // The strands' shadow model where the frame has their shadow map (render/plan.rs).
    uint shadows = uint(frame.raymarch.w);
    bool ao_on = frame.ao.y > 0.5;

    float transmittance = 1.0;
    vec3 color = vec3(0.0);
    float surface_depth = -1.0;
    float last_depth = -1.0;
    int samples = 0;
    for (int k = 0; k < max_steps; ++k) {
        float t = t_start + (float(k) + 0.5) * step_world;
        if (t > hit.y) break;
        vec3 p = eye + dir * t;
        vec3 pv = (p - frame.volume_origin.xyz) / voxel;
        if (frame.volume_flags.x != 0u) {
            ivec3 c = clamp(ivec3(floor(pv)) / cell, ivec3(0), cells - 1);
            if (texelFetch(occupancy, c, 0).r == 0u) {
                // Leave this empty cell: jump to the last lattice sample inside it.
                vec3 lo = vec3(c * cell) * voxel + frame.volume_origin.xyz;
                vec2 cell_hit = box_hit(eye, dir, lo, lo + vec3(cell) * voxel);
                float k_exit = floor((cell_hit.y - t_start) / step_world - 0.5);
                k = max(k, int(k_exit));
                continue;
            }
        }
        float depth = projected_depth(p);
        if (depth > opaque_depth) break;
        samples++;
        vec3 uvw = pv / size;
        float density = density_at(uvw);
        if (density <= 0.0) continue;
        mat3 m = moments_at(uvw);
        float tau = density * width_voxels(p + offset) * frame.shading.z * crossing_factor(m, dir) * step_voxels;
        float stopped = 1.0 - exp(-tau);
        if (stopped <= 0.0) continue;
        vec3 shade = kajiya_kay_moments(m, frame.volume_color.rgb, frame.light_intensity.rgb, frame.shading.x, frame.light_direction.xyz, dir, lobes);
        vec3 q = p + strand_mass_offset(uvw, density) * voxel;
        float shadow = 1.0;
        if (shadows == SHADOWS_ADSM) shadow = adsm_visibility(q + offset, frame.shading.z);
        else if (shadows == SHADOWS_VOLUME) shadow = volume_visibility(q, offset);
        float ao = ao_on ? volume_ambient_occlusion(q, offset) : 1.0;
        color += transmittance * stopped * apply_shading_mode(shade, shadow, ao);
        transmittance *= 1.0 - stopped;
        last_depth = depth;
        if (surface_depth < 0.0 && transmittance <= 0.5) surface_depth = depth;
        if (frame.volume_flags.z != 0u && transmittance < 1.0 / 512.0) break;
    }
    float alpha = 1.0 - transmittance;
    float coverage = dithered ? alpha : alpha * level;
    return Marched(color, alpha, coverage, surface_depth >= 0.0 ? surface_depth : last_depth, samples);
}
