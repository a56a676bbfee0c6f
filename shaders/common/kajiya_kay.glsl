// Kajiya-Kay hair shading (Kajiya & Kay 1989), as the reference uses it:
// diffuse = colour * sin(T, L); specular = intensity * max(cos(T,L)cos(T,V) + sin(T,L)sin(T,V), 0)^p
// where V points from the eye to the shaded point, which places the highlight on the
// mirror cone of L around the strand.
//
// The model in two steps: the two cosines, which vary smoothly along a strand (the strand
// rasterizers compute them per vertex and interpolate them), then the rest, per pixel, so
// that a narrow highlight inside a long segment stays where it is (colour lit per vertex and
// interpolated moved the default view's FLIP without shadows from 0.026 to 0.039).

// x: cos(T, L), y: cos(T, V).
vec2 kajiya_kay_cosines(vec3 tangent, vec3 to_light, vec3 from_eye) {
    return vec2(dot(tangent, to_light), dot(tangent, from_eye));
}

vec3 kajiya_kay_from_cosines(vec3 color, vec3 intensity, float exponent, vec2 cosines) {
    float cos_tl = cosines.x;
    float cos_tv = cosines.y;
    float sin_tl = sqrt(max(1.0 - cos_tl * cos_tl, 0.0));
    float sin_tv = sqrt(max(1.0 - cos_tv * cos_tv, 0.0));
    vec3 diffuse = color * sin_tl;
    float cone = max(cos_tl * cos_tv + sin_tl * sin_tv, 0.0);
    vec3 specular = intensity * pow(cone, exponent);
    return diffuse + specular;
}

vec3 kajiya_kay(vec3 color, vec3 intensity, float exponent, vec3 tangent, vec3 to_light, vec3 from_eye) {
    return kajiya_kay_from_cosines(color, intensity, exponent, kajiya_kay_cosines(tangent, to_light, from_eye));
}
