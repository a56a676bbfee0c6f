// Kajiya-Kay averaged over a distribution of strand directions, given by its second moments
// M (trace 1): M's eigenvectors are the distribution's axes and its eigenvalues their weights,
// so the average is taken over three lobes (`volume_shading = lobes`), or along the main axis
// alone (`axis`). Both are symmetric in t -> -t, as Kajiya-Kay is.

// Eigenvalues (descending) and unit eigenvectors (columns) of a symmetric 3x3 matrix.
void symmetric_eigen(mat3 a, out vec3 values, out mat3 vectors) {
    float p1 = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    if (p1 < 1e-12) {
        values = vec3(a[0][0], a[1][1], a[2][2]);
        vectors = mat3(1.0);
        // Sort the diagonal's axes by value.
        for (int i = 0; i < 2; ++i) {
            for (int j = 0; j < 2 - i; ++j) {
                if (values[j] < values[j + 1]) {
                    float v = values[j]; values[j] = values[j + 1]; values[j + 1] = v;
                    vec3 e = vectors[j]; vectors[j] = vectors[j + 1]; vectors[j + 1] = e;
                }
            }
        }
        return;
    }
    float q = (a[0][0] + a[1][1] + a[2][2]) / 3.0;
    float p2 = (a[0][0] - q) * (a[0][0] - q) + (a[1][1] - q) * (a[1][1] - q) + (a[2][2] - q) * (a[2][2] - q) + 2.0 * p1;
    float p = sqrt(p2 / 6.0);
    mat3 b = (a - q * mat3(1.0)) / p;
    float r = clamp(determinant(b) * 0.5, -1.0, 1.0);
    float phi = acos(r) / 3.0;
    float l1 = q + 2.0 * p * cos(phi);
    float l3 = q + 2.0 * p * cos(phi + 2.0943951);
    values = vec3(l1, 3.0 * q - l1 - l3, l3);
    // An eigenvector of l: the largest cross product of two rows of (A - l I).
    for (int k = 0; k < 3; k += 2) {
        mat3 s = a - values[k] * mat3(1.0);
        vec3 c0 = cross(s[0], s[1]);
        vec3 c1 = cross(s[0], s[2]);
        vec3 c2 = cross(s[1], s[2]);
        vec3 best = dot(c0, c0) > dot(c1, c1) ? c0 : c1;
        best = dot(best, best) > dot(c2, c2) ? best : c2;
        vectors[k] = dot(best, best) > 1e-20 ? normalize(best) : vec3(k == 0 ? 1.0 : 0.0, 0.0, k == 2 ? 1.0 : 0.0);
    }
    vectors[1] = normalize(cross(vectors[2], vectors[0]) + vec3(1e-20));
}

// Kajiya-Kay of the strands whose directions have moments `m`, seen along `from_eye`.
vec3 kajiya_kay_moments(mat3 m, vec3 color, vec3 intensity, float exponent, vec3 to_light, vec3 from_eye, bool lobes) {
    vec3 values;
    mat3 axes;
    symmetric_eigen(m, values, axes);
    if (!lobes) {
        return kajiya_kay(color, intensity, exponent, axes[0], to_light, from_eye);
    }
    vec3 w = max(values, vec3(0.0));
    w /= max(w.x + w.y + w.z, 1e-6);
    return w.x * kajiya_kay(color, intensity, exponent, axes[0], to_light, from_eye)
         + w.y * kajiya_kay(color, intensity, exponent, axes[1], to_light, from_eye)
         + w.z * kajiya_kay(color, intensity, exponent, axes[2], to_light, from_eye);
}
