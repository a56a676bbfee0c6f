#version 460
// Raymarch the density volume from the eye: accumulate normalized density until it reaches
// the isosurface, shade that point with the strands' Kajiya-Kay using the voxel tangent, and
// append it to the linked list (so it sorts with strands and later meshes). Thin regions that
// never reach the isosurface get the reference's "fake transparency": alpha = sum / threshold.
layout(early_fragment_tests) in;

#include "common/frame.glsl"
#include "common/kajiya_kay.glsl"
#include "ppll/ppll.glsl"
#include "volume/sample_volume.glsl"
#include "common/instances.glsl"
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

void main() {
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
    float step_world = frame.raymarch.y * voxel;
    int max_steps = int(frame.raymarch.z);
    float opaque_depth = texelFetch(scene_depth, ivec2(gl_FragCoord.xy), 0).r;
    int cell = int(frame.volume_size.w);
    ivec3 cells = (ivec3(frame.volume_size.xyz) + cell - 1) / cell;

    float threshold = frame.raymarch.x;
    float accumulated = 0.0;
    float previous = 0.0;
    bool found = false;
    bool entered = false;
    vec3 surface = vec3(0.0);
    vec3 entry = vec3(0.0);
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
        if (projected_depth(p) > opaque_depth) break;
        float d = density_at(pv / size);
        samples++;
        if (d > 0.0 && !entered) {
            entered = true;
            entry = p;
        }
        if (!found) {
            float next = accumulated + d;
            if (next >= threshold) {
                // Place the surface between the last two samples where the sum crosses.
                float f = d > 0.0 ? (threshold - accumulated) / d : 1.0;
                surface = p - dir * step_world * (1.0 - f);
                found = true;
            }
            accumulated = next;
        }
        if (found && frame.volume_flags.z != 0u) break;
    }
    atomicAdd(raymarch_rays, 1u);
    atomicAdd(raymarch_samples, uint(samples));
    if (!entered) discard;
    float alpha = clamp(accumulated / threshold, 0.0, 1.0);
    vec3 point = found ? surface : entry;

    vec3 uvw = volume_uvw(point);
    vec3 tangent = textureLod(tangent_volume, uvw, 0.0).xyz;
    tangent = dot(tangent, tangent) > 1e-8 ? normalize(tangent) : vec3(0.0, 1.0, 0.0);
    vec3 color = kajiya_kay(frame.volume_color.rgb, frame.light_intensity.rgb, frame.shading.x,
                            tangent, frame.light_direction.xyz, dir);
    // The volume shadows itself whatever the strands use (as the reference's raymarcher):
    // raymarching needs no shadow map.
    float shadow = frame.flags.y != SHADOWS_NONE ? volume_visibility(point, frame.shading.z) : 1.0;
    float ao = frame.ao.w > 0.5 ? local_ambient_occlusion(point) : 1.0;
    color = apply_shading_mode(color, shadow, ao);
    float coverage = dithered ? alpha : alpha * level;
    if (coverage < 0.5 / 255.0) discard;
    ppll_insert(ivec2(gl_FragCoord.xy), vec4(color, coverage), projected_depth(point));
}
