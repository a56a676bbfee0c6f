// Where a ray origin + t dir enters and leaves the box [lo, hi]: (t_enter, t_leave); it misses
// where t_leave <= t_enter. Shared by the raymarch and occlusion culling's march.
vec2 box_hit(vec3 origin, vec3 dir, vec3 lo, vec3 hi) {
    vec3 inv = 1.0 / dir;
    vec3 t0 = (lo - origin) * inv;
    vec3 t1 = (hi - origin) * inv;
    vec3 near = min(t0, t1);
    vec3 far = max(t0, t1);
    return vec2(max(max(near.x, near.y), near.z), min(min(far.x, far.y), far.z));
}
