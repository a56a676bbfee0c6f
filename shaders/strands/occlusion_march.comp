#version 460
#define FRAME_IN_PRIVATE_MEMORY
// Occlusion culling, step 1 (render/occlusion.rs): one view ray per OCCLUSION_TILE² pixels
// through the hair volume of the first rasterized copy, front to back, until the drawn
// strands' expected optical depth (sample_volume.glsl's model, scaled by the level of
// detail's share of it, push.params.x) reaches the depth that hides (push.params.y). The
// depth there (the end of that step: never nearer than the crossing) is where the hair hides
// what lies behind; a ray that never gets there stores NOT_HIDDEN, beyond any fragment.
//
// Reads: frame uniforms, instances, density, moments and occupancy. Writes: the raw
// occlusion depth.
layout(local_size_x = 8, local_size_y = 8) in;

#include "common/frame.glsl"
#include "volume/sample_volume.glsl"
#include "common/instances.glsl"
#include "common/box_hit.glsl"

layout(set = 0, binding = BINDING_OCCLUSION_RAW, r32f) uniform writeonly image2D occlusion_raw;
layout(set = 0, binding = BINDING_OCCUPANCY) uniform usampler3D occupancy;

layout(push_constant) uniform OcclusionPush {
    // Clip space -> world.
    mat4 inverse_view_proj;
    // x: the drawn strands' share of the whole set's optical depth; y: the optical depth
    // that hides what lies behind (render/occlusion.rs, HIDDEN_OPTICAL_DEPTH); z: the
    // dilation's rings (occlusion_dilate.comp); w unused.
    vec4 params;
    // xy: the first raw texel marched, zw: the first texel dilated (the part of the map the
    // hair's screen rect reads, render/occlusion.rs).
    uvec4 origins;
} push;

// NDC depth beyond the far plane: nothing is hidden.
const float NOT_HIDDEN = 2.0;

void main() {
    LOAD_FRAME
    ivec2 texel = ivec2(gl_GlobalInvocationID.xy + push.origins.xy);
    if (any(greaterThanEqual(texel, imageSize(occlusion_raw)))) return;
    vec2 pixel = (vec2(texel) + 0.5) * float(OCCLUSION_TILE);
    vec2 ndc = pixel * frame.viewport.zw * 2.0 - 1.0;
    vec4 far_point = push.inverse_view_proj * vec4(ndc, 1.0, 1.0);
    vec3 eye = frame.eye.xyz;
    vec3 dir = normalize(far_point.xyz / far_point.w - eye);
    // The volume lies in the style's space; this copy's offset places it in the world.
    vec3 offset = instances[0].xyz;
    vec3 lo = frame.volume_origin.xyz + offset;
    vec3 hi = lo + vec3(frame.volume_size.xyz) * frame.volume_origin.w;
    vec2 hit = box_hit(eye, dir, lo, hi);
    float enter = max(hit.x, 0.0);
    float leave = hit.y;
    float depth = NOT_HIDDEN;
    // Steps of at most a voxel through occupied cells; an empty cell is crossed in one jump
    // (the occupancy is dilated by a voxel, so the trilinear density there is zero).
    float voxel = frame.volume_origin.w;
    float cell = float(frame.volume_size.w);
    ivec3 last_cell = textureSize(occupancy, 0) - 1;
    float t = enter;
    float tau = 0.0;
    while (t < leave) {
        vec3 pv = (eye + dir * t - offset - frame.volume_origin.xyz) / voxel;
        ivec3 c = clamp(ivec3(floor(pv / cell)), ivec3(0), last_cell);
        if (texelFetch(occupancy, c, 0).r == 0u) {
            vec3 cell_lo = vec3(c) * cell * voxel + frame.volume_origin.xyz + offset;
            t = max(box_hit(eye, dir, cell_lo, cell_lo + cell * voxel).y, t + 1e-3 * voxel);
            continue;
        }
        float span = min(voxel, leave - t);
        vec3 q = eye + dir * (t + 0.5 * span);
        tau += extinction(q - offset, q, dir) * (span / voxel) * push.params.x;
        t += span;
        if (tau >= push.params.y) {
            vec4 clip = frame.view_proj * vec4(eye + dir * t, 1.0);
            depth = clip.z / clip.w;
            break;
        }
    }
    imageStore(occlusion_raw, texel, vec4(depth));
}
