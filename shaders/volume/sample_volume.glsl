// The hair volume as a far-field model of the strands (the volume path, volume shadows and
// AO of both paths read it through these functions).
//
// A voxel holds D, the strand length inside it (in voxels of length) weighted by each
// strand's opacity weight (colour alpha × relative thickness), and the second moments M of
// the strands' tangents (trace 1). Strands of width w and opacity alpha (`hair_alpha`) met by
// a ray of direction d: the expected number of crossings per unit of path is the length per
// volume times w times the mean |t × d| over the strands, and each stops the ray with
// probability alpha. Independent crossings give Beer-Lambert: transmittance exp(-tau), with
// tau per voxel of path = D × (w / voxel) × alpha × |t × d| (the stochastic transparency of
// the strands, in expectation). Everything is per unit of length, so the image converges as
// the steps and the grid get finer. w is `strand_width` pixels at the point's view depth in
// pixel mode, the style's thickest thickness × `thickness_scale` in world mode (the weight
// carries each strand's own thickness).
layout(set = 0, binding = BINDING_DENSITY) uniform sampler3D density_volume;
layout(set = 0, binding = BINDING_MOMENTS_A) uniform sampler3D moments_a;
layout(set = 0, binding = BINDING_MOMENTS_B) uniform sampler3D moments_b;
layout(set = 0, binding = BINDING_TRANSMITTANCE) uniform sampler3D transmittance_volume;
layout(set = 0, binding = BINDING_AO_VOLUME) uniform sampler3D ao_volume;

// Style-space position -> normalized volume coordinates.
vec3 volume_uvw(vec3 p) {
    return (p - frame.volume_origin.xyz) / (frame.volume_origin.w * vec3(frame.volume_size.xyz));
}

float density_at(vec3 uvw) {
    return textureLod(density_volume, uvw, 0.0).r;
}

// The normalized tangent second moments at uvw (trilinear, so sign-free and smooth).
mat3 moments_at(vec3 uvw) {
    vec4 a = textureLod(moments_a, uvw, 0.0);
    vec2 b = textureLod(moments_b, uvw, 0.0).xy;
    return mat3(a.x, a.w, b.x, a.w, a.y, b.y, b.x, b.y, a.z);
}

// Mean |t × d| of the strands (|sin| of their angle to d), from the moments: sqrt(1 - dᵀMd)
// is the root mean square (exact when the strands are parallel).
float crossing_factor(mat3 m, vec3 d) {
    return sqrt(clamp(1.0 - dot(d, m * d), 0.0, 1.0));
}

// Strand width in voxels at `world` (a point as drawn: with its instance offset).
float width_voxels(vec3 world) {
    float w = frame.widths.x > 0.5 ? frame.widths.z
                                   : frame.widths.w * frame.widths.y * max(dot(world - frame.eye.xyz, frame.view_forward.xyz), 0.0);
    return w / frame.volume_origin.w;
}

// Optical depth per voxel of path of strands of density `density` drawn at `world`, crossing
// the path at right angles: D × (w / voxel) × alpha.
float depth_across(float density, vec3 world) {
    return density * width_voxels(world) * frame.shading.z;
}

// The same at style-space `p`, read from the volume.
float density_depth(vec3 p, vec3 world) {
    return depth_across(density_at(volume_uvw(p)), world);
}

// Optical depth per voxel of path at style-space `p` (drawn at `world`) along `d`.
float extinction(vec3 p, vec3 world, vec3 d) {
    vec3 uvw = volume_uvw(p);
    float density = density_at(uvw);
    if (density <= 0.0) return 0.0;
    return depth_across(density, world) * crossing_factor(moments_at(uvw), d);
}

// Distance (voxels) from p (voxels) along d to where it leaves the box.
float exit_distance(vec3 p, vec3 d) {
    vec3 size = vec3(frame.volume_size.xyz);
    vec3 t_exit;
    for (int i = 0; i < 3; ++i) {
        t_exit[i] = d[i] > 1e-6 ? (size[i] - p[i]) / d[i] : d[i] < -1e-6 ? -p[i] / d[i] : 1e30;
    }
    return max(min(min(t_exit.x, t_exit.y), t_exit.z), 0.0);
}

// The expected optical depth a march leaving a strand gathers from that strand itself, per
// voxel of its width and unit alpha: its length is box-splatted into its voxel and read back
// through a trilinear tent, so the march crosses that kernel's cross-section from a point
// uniform in the voxel; the half-line integral, averaged over the point and the direction,
// is 0.38 (Monte Carlo; the angle to the strand cancels against |t x d|).
const float OWN_STRAND_DEPTH = 0.38;

// Transmittance from style-space `p` along `d` for `reach` voxels (or to the box), in steps
// of `step` voxels; `offset` places the style in the world. The reference's secondary rays
// skip only the segment they leave from; so this march starts at p and takes out the
// strand's own share (OWN_STRAND_DEPTH) rather than skipping a distance, which would also
// skip the neighbours that shade it in dense hair. With `fixed_crossing` (a constant at each
// call) the strands' crossing factor along d is `crossing` over the whole march instead of
// read from the moments at each sample.
float march_transmittance_crossing(vec3 p, vec3 offset, vec3 d, float reach, float step, bool fixed_crossing, float crossing) {
    vec3 pv = (p - frame.volume_origin.xyz) / frame.volume_origin.w;
    float span = min(exit_distance(pv, d), reach);
    int steps = int(ceil(span / step));
    float tau = 0.0;
    for (int i = 0; i < steps; ++i) {
        float s = min((float(i) + 0.5) * step, span);
        vec3 q = p + d * (s * frame.volume_origin.w);
        tau += fixed_crossing ? density_depth(q, q + offset) * crossing : extinction(q, q + offset, d);
    }
    float own = OWN_STRAND_DEPTH * width_voxels(p + offset) * frame.shading.z;
    return exp(-max(tau * span / max(float(steps), 1.0) - own, 0.0));
}

float march_transmittance(vec3 p, vec3 offset, vec3 d, float reach, float step) {
    return march_transmittance_crossing(p, offset, d, reach, step, false, 0.0);
}

// A fixed set of directions spread over the sphere (the face and corner directions of a cube).
vec3 ao_direction(int i) {
    if (i < 6) {
        vec3 axis = vec3(0.0);
        axis[i % 3] = i < 3 ? 1.0 : -1.0;
        return axis;
    }
    int c = i - 6;
    return normalize(vec3(c & 1, (c >> 1) & 1, (c >> 2) & 1) * 2.0 - 1.0);
}

// Ambient occlusion at `p`: the mean over AO_DIRECTIONS directions of the transmittance within
// the AO radius (world), what the reference's AO rays measure for a strand point. With
// `fixed_crossing` the strands' crossing factor along each direction comes from the moments
// at p, so a sample reads the density alone: the moments are at half resolution and
// filtered, so they hold over a few voxels.
float march_ambient_occlusion_with(vec3 p, vec3 offset, float reach, bool fixed_crossing) {
    float step = max(reach / float(AO_STEPS), 0.5);
    mat3 moments = fixed_crossing ? moments_at(volume_uvw(p)) : mat3(0.0);
    float sum = 0.0;
    for (int i = 0; i < AO_DIRECTIONS; ++i) {
        vec3 d = ao_direction(i);
        sum += march_transmittance_crossing(p, offset, d, reach, step, fixed_crossing, crossing_factor(moments, d));
    }
    return sum / float(AO_DIRECTIONS);
}

// The moments at p up to AO_FIXED_MOMENTS_REACH voxels (the default radius, ao_radius 0.05
// of the hair's, spans at most 11 at the automatic resolutions), each sample's beyond. A
// CPU driver runs both sides of a branch, so the density test in `extinction` saved no
// fetch: with the moments read at each sample the AO took 3.4 times as long.
float march_ambient_occlusion(vec3 p, vec3 offset) {
    float reach = frame.ao.x / frame.volume_origin.w;
    if (reach <= float(AO_FIXED_MOMENTS_REACH)) return march_ambient_occlusion_with(p, offset, reach, true);
    return march_ambient_occlusion_with(p, offset, reach, false);
}

// Self-shadowing from the volume at style-space `p`: the cached light transmittance
// (`cached`), or a march per call. Callers that loop pass a constant, one copy of the loop
// per value (march.glsl, rasterize.comp): with the march's code in the loop, even untaken,
// the cached loop ran a third slower on lavapipe.
float volume_visibility_from(bool cached, vec3 p, vec3 offset) {
    if (cached) {
        return textureLod(transmittance_volume, volume_uvw(p), 0.0).r;
    }
    return march_transmittance(p, offset, frame.light_direction.xyz, 1e30, 1.0);
}

// Ambient occlusion at style-space `p`: cached per cell with the transmittance, or a march.
float volume_ambient_occlusion_from(bool cached, vec3 p, vec3 offset) {
    if (cached) {
        return textureLod(ao_volume, volume_uvw(p), 0.0).r;
    }
    return march_ambient_occlusion(p, offset);
}
