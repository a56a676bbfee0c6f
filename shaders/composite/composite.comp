#version 460
// Hair (premultiplied, linear) over the meshes where they drew, else over the background,
// encoded to sRGB; counts hair pixels. A coarse raymarch (render/raymarch_scale.rs) is
// upsampled bilinearly over the hair colour target first.
layout(local_size_x = 8, local_size_y = 8) in;
#include "interface.glsl"

layout(set = 0, binding = BINDING_HAIR_COLOR_TARGET, rgba16f) uniform readonly image2D hair_color;
layout(set = 0, binding = BINDING_OUTPUT_IMAGE, rgba8) uniform writeonly image2D output_image;
layout(set = 0, binding = BINDING_COUNTERS, std430) buffer Counters { uint frame_counters[FRAME_COUNTER_SLOTS]; };
layout(set = 0, binding = BINDING_MESH_COLOR, rgba16f) uniform readonly image2D mesh_color;  // opaque where a mesh is
layout(set = 0, binding = BINDING_COARSE_RAYMARCH, rgba16f) uniform readonly image2D coarse_raymarch;  // premultiplied

layout(push_constant) uniform Push {
    vec4 background;  // linear rgb
    uvec2 size;
    uvec2 origin;  // the first pixel of the part composited (render/composite.rs)
    uint meshes;  // 1: mesh_color is the view's size
    uint coarse;  // 1: the raymarch drew into coarse_raymarch
} push;

shared uint group_hair_pixels;

// The coarse raymarch at pixel p: both images cover the same view, so a pixel's centre lies
// at the same fraction of each (the coarse side is rounded up); bilinear between the four
// nearest coarse texels, clamped at the edges. Premultiplied colour interpolates as light.
vec4 coarse_at(ivec2 p) {
    ivec2 coarse_size = imageSize(coarse_raymarch);
    vec2 at = (vec2(p) + 0.5) / vec2(push.size) * vec2(coarse_size) - 0.5;
    ivec2 lo = ivec2(floor(at));
    vec2 f = at - vec2(lo);
    ivec2 hi = min(lo + 1, coarse_size - 1);
    lo = max(lo, ivec2(0));
    vec4 bottom = mix(imageLoad(coarse_raymarch, lo), imageLoad(coarse_raymarch, ivec2(hi.x, lo.y)), f.x);
    vec4 top = mix(imageLoad(coarse_raymarch, ivec2(lo.x, hi.y)), imageLoad(coarse_raymarch, hi), f.x);
    return mix(bottom, top, f.y);
}

vec3 linear_to_srgb(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    bvec3 low = lessThanEqual(c, vec3(0.0031308));
    return mix(1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, c * 12.92, vec3(low));
}

void main() {
    if (gl_LocalInvocationIndex == 0) group_hair_pixels = 0;
    barrier();
    uvec2 at = gl_GlobalInvocationID.xy + push.origin;
    ivec2 p = ivec2(at);
    if (all(lessThan(at, push.size))) {
        vec4 hair = imageLoad(hair_color, p);
        if (push.coarse != 0u) {
            vec4 marched = coarse_at(p);
            hair = marched + hair * (1.0 - marched.a);
        }
        vec3 behind = push.background.rgb;
        if (push.meshes != 0u) {
            vec4 mesh = imageLoad(mesh_color, p);
            behind = mix(behind, mesh.rgb, mesh.a);
        }
        vec3 color = hair.rgb + behind * (1.0 - hair.a);
        imageStore(output_image, p, vec4(linear_to_srgb(color), 1.0));
        if (hair.a > 0.0) atomicAdd(group_hair_pixels, 1u);
    }
    barrier();
    // One global atomic per group keeps the counter cheap in host-visible memory.
    if (gl_LocalInvocationIndex == 0 && group_hair_pixels > 0) atomicAdd(frame_counters[FRAME_COUNTER_HAIR_PIXELS], group_hair_pixels);
}
