#version 460
#define FRAME_IN_PRIVATE_MEMORY
// Volume lighting once per cell of a small volume per frame, instead of once per shaded
// point: the light's transmittance (a march towards the light through the strands' optical
// depth) and the ambient occlusion (the mean transmittance within the AO radius over a fixed
// set of directions). Both vary slowly; the density is sampled trilinearly. Only cells near
// hair are marched: what reads them (strands, raymarch samples) lies where the density is, so
// a cell whose trilinear reach has no occupied occupancy cell keeps the unshadowed 1.
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;
#include "common/frame.glsl"
#include "volume/sample_volume.glsl"

layout(set = 0, binding = BINDING_TRANSMITTANCE_OUT, r8) uniform writeonly image3D transmittance_out;
layout(set = 0, binding = BINDING_AO_OUT, r8) uniform writeonly image3D ao_out;
layout(set = 0, binding = BINDING_OCCUPANCY) uniform usampler3D occupancy;

// Is there hair within one lighting cell of cell `id` (of `size` per axis)? The occupancy is
// dilated by a voxel already; the cell's trilinear reach is one cell each way.
bool near_hair(ivec3 id, ivec3 size) {
    vec3 cell_voxels = vec3(frame.volume_size.xyz) / vec3(size);
    ivec3 last = textureSize(occupancy, 0) - 1;
    ivec3 lo = clamp(ivec3(floor(vec3(id - 1) * cell_voxels / float(OCCUPANCY_CELL))), ivec3(0), last);
    ivec3 hi = clamp(ivec3(floor(vec3(id + 2) * cell_voxels / float(OCCUPANCY_CELL))), ivec3(0), last);
    for (int z = lo.z; z <= hi.z; ++z)
        for (int y = lo.y; y <= hi.y; ++y)
            for (int x = lo.x; x <= hi.x; ++x)
                if (texelFetch(occupancy, ivec3(x, y, z), 0).r != 0u) return true;
    return false;
}

void main() {
    LOAD_FRAME
    ivec3 size = imageSize(transmittance_out);
    if (any(greaterThanEqual(ivec3(gl_GlobalInvocationID), size))) return;
    if (!near_hair(ivec3(gl_GlobalInvocationID), size)) {
        imageStore(transmittance_out, ivec3(gl_GlobalInvocationID), vec4(1.0));
        imageStore(ao_out, ivec3(gl_GlobalInvocationID), vec4(1.0));
        return;
    }
    vec3 uvw = (vec3(gl_GlobalInvocationID) + 0.5) / vec3(size);
    vec3 p = frame.volume_origin.xyz + uvw * frame.volume_origin.w * vec3(frame.volume_size.xyz);
    float cell = float(frame.volume_size.x) / float(size.x);
    // The style as drawn without an instance offset (pixel-mode widths use its view depth).
    vec3 offset = vec3(0.0);
    // The light's march only where something reads it: volume shadows on the strands
    // (flags.y) or on the raymarched copies (raymarch.w); with ADSM and AO alone this pass
    // computes only the AO.
    bool read = frame.flags.y == SHADOWS_VOLUME || uint(frame.raymarch.w) == SHADOWS_VOLUME;
    float light = read ? march_transmittance(p, offset, frame.light_direction.xyz, 1e30, cell) : 1.0;
    imageStore(transmittance_out, ivec3(gl_GlobalInvocationID), vec4(light));
    float ao = frame.ao.y > 0.5 ? march_ambient_occlusion(p, offset) : 1.0;
    imageStore(ao_out, ivec3(gl_GlobalInvocationID), vec4(ao));
}
