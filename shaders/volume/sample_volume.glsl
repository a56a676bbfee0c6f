// Sampling the hair volumes: normalized density, mean tangent, light transmittance.
layout(set = 0, binding = BINDING_DENSITY) uniform sampler3D density_volume;
layout(set = 0, binding = BINDING_TANGENT_VOLUME) uniform sampler3D tangent_volume;
layout(set = 0, binding = BINDING_TRANSMITTANCE) uniform sampler3D transmittance_volume;

// World position -> normalized volume coordinates.
vec3 volume_uvw(vec3 world) {
    return (world - frame.volume_origin.xyz) / (frame.volume_origin.w * vec3(frame.volume_size.xyz));
}

float density_at(vec3 uvw) {
    return textureLod(density_volume, uvw, 0.0).r;
}

// Light transmittance (1 - alpha)^strands by marching the density towards the light, with
// steps of `step` voxels (the integral is scaled to match).
float march_transmittance(vec3 world, float alpha, float step) {
    vec3 size = vec3(frame.volume_size.xyz);
    vec3 p = (world - frame.volume_origin.xyz) / frame.volume_origin.w;  // voxels
    vec3 dir = frame.light_direction.xyz;
    // Distance to leave the box along the light direction, in voxels: per axis, to the face
    // the direction points at (an axis the light runs parallel to never ends the march).
    vec3 t_exit;
    for (int i = 0; i < 3; ++i) {
        t_exit[i] = dir[i] > 1e-6 ? (size[i] - p[i]) / dir[i] : dir[i] < -1e-6 ? -p[i] / dir[i] : 1e30;
    }
    float length_voxels = min(min(t_exit.x, t_exit.y), t_exit.z);
    int steps = int(ceil(max(length_voxels, 0.0) / step));
    float integral = 0.0;
    // Start a step out so a point does not shadow itself.
    for (int i = 1; i <= steps; ++i) {
        integral += textureLod(density_volume, (p + dir * (float(i) * step)) / size, 0.0).r;
    }
    return pow(1.0 - alpha, integral * step * frame.raymarch.w);
}

// Local ambient occlusion (reference: 8 taps at the corners of a cube of half-edge `radius`
// voxels, each clamped, AO = (1 - sum / 8)^exponent).
float local_ambient_occlusion(vec3 world) {
    vec3 uvw = volume_uvw(world);
    vec3 texel = frame.ao.x / vec3(frame.volume_size.xyz);
    float sum = 0.0;
    for (int i = 0; i < 8; ++i) {
        vec3 corner = vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1) * 2.0 - 1.0;
        sum += min(density_at(uvw + corner * texel), frame.ao.y);
    }
    return pow(max(1.0 - sum / 8.0, 0.0), frame.ao.z);
}

// Self-shadowing from the volume: the cached per-voxel transmittance or a march per call.
float volume_visibility(vec3 world, float alpha) {
    if (frame.volume_flags.y != 0u) {
        return textureLod(transmittance_volume, volume_uvw(world), 0.0).r;
    }
    return march_transmittance(world, alpha, 1.0);
}
