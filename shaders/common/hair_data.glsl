// The hair's points and segments, read as texel buffers by every pass that only reads them
// (render/geometry.rs gives each buffer a texel view): on lavapipe a texel fetch is one
// gather for a SIMD row, where a storage buffer load is a loop over the lanes with a bounds
// check each. The animation pass writes the same buffers as storage buffers.
layout(set = 0, binding = BINDING_HAIR_POSITIONS) uniform samplerBuffer hair_positions;  // xyz, w thickness
layout(set = 0, binding = BINDING_HAIR_TANGENTS) uniform samplerBuffer hair_tangents;    // xyz, w density factor
layout(set = 0, binding = BINDING_HAIR_COLORS) uniform usamplerBuffer hair_colors;       // RGBA8, sRGB rgb
layout(set = 0, binding = BINDING_HAIR_INDICES) uniform usamplerBuffer hair_indices;     // 2 points per segment

vec4 hair_position(uint point) {
    return texelFetch(hair_positions, int(point));
}

vec4 hair_tangent(uint point) {
    return texelFetch(hair_tangents, int(point));
}

uint hair_color(uint point) {
    return texelFetch(hair_colors, int(point)).r;
}

uint hair_index(uint i) {
    return texelFetch(hair_indices, int(i)).r;
}
