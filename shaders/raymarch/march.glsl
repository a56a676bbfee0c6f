// The march shared by the raymarcher's two outputs (raymarch.frag: into the linked list,
// sorted with strands; raymarch_direct.frag: blended straight into the colour target when
// the frame has nothing to sort). The hair volume from the eye as a participating medium: at
// each sample the strands' optical depth (sample_volume.glsl) gives the light the step stops,
// shaded (once per pair of samples at the automatic step) with Kajiya-Kay averaged over the
// strands' directions there, times the shadow (the strands' own model: ADSM or the volume's
// transmittance) and the volume's AO; front to back until nothing gets through.
#include "common/frame.glsl"
#include "common/kajiya_kay.glsl"
#include "volume/sample_volume.glsl"
#include "common/box_hit.glsl"
#include "volume/hair_lobes.glsl"
#include "common/instances.glsl"
layout(set = 0, binding = BINDING_SHADOW_MAP) uniform sampler2D shadow_map;
#include "common/adsm.glsl"
layout(set = 0, binding = BINDING_OCCUPANCY) uniform usampler3D occupancy;
layout(set = 0, binding = BINDING_SCENE_DEPTH) uniform sampler2D scene_depth;

layout(location = 0) in vec3 world_position;
layout(location = 1) flat in vec4 instance;

// View pixels per ray along each axis: 1, or render/raymarch_scale.rs's coarse scale, where
// the march draws into a smaller target that the composite upsamples (raymarch_direct.frag)
// or that coarse_link.comp links into the linked list (raymarch_coarse.frag).
layout(push_constant) uniform RaymarchPush { uint pixel_scale; } raymarch_push;

// The first view pixel of this ray's block.
ivec2 view_pixel() {
    return ivec2(gl_FragCoord.xy) * int(raymarch_push.pixel_scale);
}

// The opaque depth the ray stops at: its pixel's, or the farthest in its block (each of the
// block's pixels then keeps its hair; automatic coarse marches run only without meshes).
float opaque_depth_of_block() {
    ivec2 first = view_pixel();
    ivec2 last = min(first + int(raymarch_push.pixel_scale), textureSize(scene_depth, 0)) - 1;
    float depth = 0.0;
    for (int y = first.y; y <= last.y; ++y) {
        for (int x = first.x; x <= last.x; ++x) {
            depth = max(depth, texelFetch(scene_depth, ivec2(x, y), 0).r);
        }
    }
    return depth;
}

// The march runs in the style's own space; `offset` places this instance in the world.
vec3 offset;

// Where, in voxels from the sample, the strands it sees lie on average: the filtered density
// at p is the strands' length weighted by the filter around p, whose centroid sits
// sigma^2 * grad(rho) / rho from p (sigma^2 the filter's variance per axis: a box splat, 1/12,
// read through a trilinear tent, 1/6). Density and gradient are the trilinear interpolant's
// own, from the 8 texels around p (the border beyond the volume reads zero, as the sampler's).
// With central differences the offset took seven filtered reads (56 texels), a fifth of the
// march on a CPU driver (README "Measured: the raymarch's density gradient").
struct DensityGradient {
    float density;
    vec3 gradient;  // per voxel
};

float density_texel(ivec3 texel) {
    ivec3 size = ivec3(frame.volume_size.xyz);
    if (any(lessThan(texel, ivec3(0))) || any(greaterThanEqual(texel, size))) return 0.0;
    return texelFetch(density_volume, texel, 0).r;
}

DensityGradient density_and_gradient(vec3 uvw) {
    vec3 x = uvw * vec3(frame.volume_size.xyz) - 0.5;
    ivec3 i = ivec3(floor(x));
    vec3 f = x - vec3(i);
    float c000 = density_texel(i);
    float c100 = density_texel(i + ivec3(1, 0, 0));
    float c010 = density_texel(i + ivec3(0, 1, 0));
    float c110 = density_texel(i + ivec3(1, 1, 0));
    float c001 = density_texel(i + ivec3(0, 0, 1));
    float c101 = density_texel(i + ivec3(1, 0, 1));
    float c011 = density_texel(i + ivec3(0, 1, 1));
    float c111 = density_texel(i + ivec3(1, 1, 1));
    // Along x at the four (y, z) corners, then bilinear in (y, z); likewise per axis.
    vec4 x0 = vec4(c000, c010, c001, c011);
    vec4 x1 = vec4(c100, c110, c101, c111);
    vec4 along_x = mix(x0, x1, f.x);  // at (y0 z0, y1 z0, y0 z1, y1 z1)
    vec4 dx = x1 - x0;
    vec2 yz0 = mix(along_x.xz, along_x.yw, f.y);  // at z0, z1
    DensityGradient g;
    g.density = mix(yz0.x, yz0.y, f.z);
    g.gradient.x = mix(mix(dx.x, dx.y, f.y), mix(dx.z, dx.w, f.y), f.z);
    g.gradient.y = mix(along_x.y - along_x.x, along_x.w - along_x.z, f.z);
    g.gradient.z = yz0.y - yz0.x;
    return g;
}

vec3 strand_mass_offset(DensityGradient g) {
    vec3 shift = 0.25 * g.gradient / g.density;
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

Marched march_ray_lit(bool cached_lighting) {
    vec3 size = vec3(frame.volume_size.xyz);
    float voxel = frame.volume_origin.w;
    offset = instance.xyz;
    float level = instance.w;
    bool dithered = frame.pool.y != 0u;
    if (dithered && lod_dither_threshold(view_pixel()) >= level) discard;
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
    float opaque_depth = opaque_depth_of_block();
    int cell = int(frame.volume_size.w);
    ivec3 cells = (ivec3(frame.volume_size.xyz) + cell - 1) / cell;
    // The strands' shadow model where the frame has their shadow map (render/plan.rs).
    uint shadows = uint(frame.raymarch.w);
    bool ao_on = frame.ao.y > 0.5;

    // Shading reads inputs coarser than the density: the moments at half resolution, the
    // cached lighting coarser still. At the automatic step (a voxel or less) each pair of
    // samples keeps its own density but is shaded once, at the point where it stops its light
    // (shading took about 5/6 of the march's time on lavapipe; FLIP against the reference
    // moved by under 0.004). Pairs sit on the lattice too, so skipping still leaves the image
    // unchanged. A coarser step shades every sample.
    int group = frame.raymarch.x <= 1.0 ? 2 : 1;
    // Clip z and w are affine along the ray: a sample's depth is two fused multiply-adds.
    vec4 clip_eye = frame.view_proj * vec4(frame.eye.xyz, 1.0);
    vec4 clip_dir = frame.view_proj * vec4(dir, 0.0);

    float transmittance = 1.0;
    vec3 color = vec3(0.0);
    float surface_depth = -1.0;
    float last_depth = -1.0;
    int samples = 0;
    for (int k = 0; k < max_steps; k += group) {
        float t = t_start + (float(k) + 0.5) * step_world;
        if (t > hit.y) break;
        vec3 p = eye + dir * t;
        vec3 pv = (p - frame.volume_origin.xyz) / voxel;
        if (frame.volume_flags.x != 0u) {
            ivec3 c = clamp(ivec3(floor(pv)) / cell, ivec3(0), cells - 1);
            if (texelFetch(occupancy, c, 0).r == 0u) {
                // Leave this empty cell: on to the pair that holds the first lattice sample
                // past it (this one, if its second sample is).
                vec3 lo = vec3(c * cell) * voxel + frame.volume_origin.xyz;
                vec2 cell_hit = box_hit(eye, dir, lo, lo + vec3(cell) * voxel);
                int past = max(k, int(floor((cell_hit.y - t_start) / step_world - 0.5))) + 1;
                int next = past / group * group;
                if (next > k) {
                    k = next - group;
                    continue;
                }
            }
        }
        vec2 zw = clip_eye.zw + t * clip_dir.zw;
        float depth_a = zw.x / zw.y;
        if (depth_a > opaque_depth) break;
        // The pair's second sample, where there is one before the box's far side and the
        // scene's opaque depth (past it the ray ends after this pair).
        float t_b = t + step_world;
        vec2 zw_b = clip_eye.zw + t_b * clip_dir.zw;
        float depth_b = zw_b.x / zw_b.y;
        bool second = group == 2 && k + 1 < max_steps && t_b <= hit.y;
        bool ends = second && depth_b > opaque_depth;
        second = second && !ends;
        vec3 p_b = p + dir * step_world;
        vec3 uvw_a = pv / size;
        vec3 uvw_b = uvw_a + dir * (step_voxels / size);
        samples += second ? 2 : 1;
        float density_a = density_at(uvw_a);
        float density_b = second ? density_at(uvw_b) : 0.0;
        if (density_a <= 0.0 && density_b <= 0.0) {
            if (ends) break;
            continue;
        }
        // The pair's moments at its middle (their own resolution is two voxels).
        mat3 m = moments_at(second ? 0.5 * (uvw_a + uvw_b) : uvw_a);
        float per_density = frame.shading.z * crossing_factor(m, dir) * step_voxels;
        float stopped_a = 1.0 - exp(-density_a * width_voxels(p + offset) * per_density);
        // A coarse step (one sample per iteration) has no second sample to weigh.
        float stopped_b = second ? 1.0 - exp(-density_b * width_voxels(p_b + offset) * per_density) : 0.0;
        float light_a = transmittance * stopped_a;
        float light_b = transmittance * (1.0 - stopped_a) * stopped_b;
        float light = light_a + light_b;
        if (light > 0.0) {
            // Shade where the pair stops its light.
            float share_b = light_b / light;
            vec3 ps = mix(p, p_b, share_b);
            vec3 uvw = mix(uvw_a, uvw_b, share_b);
            vec3 shade = kajiya_kay_moments(m, frame.volume_color.rgb, frame.light_intensity.rgb, frame.shading.x, frame.light_direction.xyz, dir, lobes);
            DensityGradient g = density_and_gradient(uvw);
            vec3 q = g.density > 0.0 ? ps + strand_mass_offset(g) * voxel : ps;
            float shadow = 1.0;
            if (shadows == SHADOWS_ADSM) shadow = adsm_visibility(q + offset, frame.shading.z);
            else if (shadows == SHADOWS_VOLUME) shadow = volume_visibility_from(cached_lighting, q, offset);
            float ao = ao_on ? volume_ambient_occlusion_from(cached_lighting, q, offset) : 1.0;
            color += light * apply_shading_mode(shade, shadow, ao);
            if (surface_depth < 0.0) {
                if (transmittance - light_a <= 0.5) surface_depth = depth_a;
                else if (transmittance - light <= 0.5) surface_depth = depth_b;
            }
            last_depth = stopped_b > 0.0 ? depth_b : depth_a;
            transmittance *= (1.0 - stopped_a) * (1.0 - stopped_b);
        }
        if (ends) break;
        if (frame.volume_flags.z != 0u && transmittance < 1.0 / 512.0) break;
    }
    float alpha = 1.0 - transmittance;
    float coverage = dithered ? alpha : alpha * level;
    return Marched(color, alpha, coverage, surface_depth >= 0.0 ? surface_depth : last_depth, samples);
}

// One copy of the march per lighting source (the cached volumes or a march per sample), each
// with only its own lookups in its loop (sample_volume.glsl: volume_visibility_from).
Marched march_ray() {
    if (frame.volume_flags.y != 0u) return march_ray_lit(true);
    return march_ray_lit(false);
}
