#version 460
// Occlusion culling, step 2 (render/occlusion.rs): the raw depths are samples at the centres
// of OCCLUSION_TILE² pixel blocks; a pixel lies in the square between the four centres around
// it, and takes the farthest of them and of `push.params.z` more rings of rays around those
// (the volume's trilinear reach, a voxel on screen: the density it reads runs on past the
// hair's edge). Texel (i, j) of the result holds that for the square whose far corner is raw
// texel (i, j) (the raw map clamped at its edges), so a pixel p reads texel
// floor((p + OCCLUSION_TILE / 2) / OCCLUSION_TILE). Where the hair's edge or depth changes
// between rays, culling then stops short rather than reaching past it.
//
// Reads: the raw occlusion depth. Writes: the occlusion depth the compute rasterizer reads.
layout(local_size_x = 8, local_size_y = 8) in;

#include "interface.glsl"

layout(set = 0, binding = BINDING_OCCLUSION_RAW, r32f) uniform readonly image2D occlusion_raw;
layout(set = 0, binding = BINDING_OCCLUSION_DEPTH, r32f) uniform writeonly image2D occlusion_depth;

// The march's (occlusion_march.comp); z: the rings of rays around the four.
layout(push_constant) uniform OcclusionPush {
    mat4 inverse_view_proj;
    vec4 params;
    uvec4 origins;
} push;

void main() {
    ivec2 texel = ivec2(gl_GlobalInvocationID.xy + push.origins.zw);
    if (any(greaterThanEqual(texel, imageSize(occlusion_depth)))) return;
    ivec2 last = imageSize(occlusion_raw) - 1;
    float farthest = 0.0;
    int rings = int(push.params.z);
    for (int y = -1 - rings; y <= rings; ++y) {
        for (int x = -1 - rings; x <= rings; ++x) {
            farthest = max(farthest, imageLoad(occlusion_raw, clamp(texel + ivec2(x, y), ivec2(0), last)).r);
        }
    }
    imageStore(occlusion_depth, texel, vec4(farthest));
}
