// Kajiya-Kay hair shading (Kajiya & Kay 1989), as the reference uses it:
// diffuse = colour * sin(T, L); specular = intensity * max(cos(T,L)cos(T,V) + sin(T,L)sin(T,V), 0)^p
// where V points from the eye to the shaded point, which places the highlight on the
// mirror cone of L around the strand.
vec3 kajiya_kay(vec3 color, vec3 intensity, float exponent, vec3 tangent, vec3 to_light, vec3 from_eye) {
    float cos_tl = dot(tangent, to_light);
    float cos_tv = dot(tangent, from_eye);
    float sin_tl = sqrt(max(1.0 - cos_tl * cos_tl, 0.0));
    float sin_tv = sqrt(max(1.0 - cos_tv * cos_tv, 0.0));
    vec3 diffuse = color * sin_tl;
    float cone = max(cos_tl * cos_tv + sin_tl * sin_tv, 0.0);
    vec3 specular = intensity * pow(cone, exponent);
    return diffuse + specular;
}
