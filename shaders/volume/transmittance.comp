#version 460
// Light transmittance once per cell of a small volume per frame, instead of once per
// shaded pixel: a march from each cell towards the light through the density, in steps of
// the cell size (shadows are smooth; the density is sampled trilinearly).
layout(local_size_x = 4, local_size_y = 4, local_size_z = 4) in;
#include "common/frame.glsl"
#include "volume/sample_volume.glsl"

layout(set = 0, binding = BINDING_TRANSMITTANCE_OUT, r8) uniform writeonly image3D transmittance_out;

void main() {
    ivec3 size = imageSize(transmittance_out);
    if (any(greaterThanEqual(ivec3(gl_GlobalInvocationID), size))) return;
    vec3 uvw = (vec3(gl_GlobalInvocationID) + 0.5) / vec3(size);
    vec3 world = frame.volume_origin.xyz + uvw * frame.volume_origin.w * vec3(frame.volume_size.xyz);
    float cell = float(frame.volume_size.x) / float(size.x);
    imageStore(transmittance_out, ivec3(gl_GlobalInvocationID), vec4(march_transmittance(world, frame.shading.z, cell)));
}
