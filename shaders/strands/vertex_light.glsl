// The vertex light cache (render/vertex_light.rs): per rasterized copy's slot and strand point,
// its shadow and AO as two 16-bit fixed-point values (the volumes' light is 8-bit), as the
// compute rasterizer lit it. A texel buffer: on lavapipe its load is one gather for a SIMD row.
layout(set = 0, binding = BINDING_VERTEX_LIGHT, r32ui) uniform uimageBuffer vertex_light;

uint vertex_light_pack(vec2 visibility) {
    return packUnorm2x16(visibility);
}

vec2 vertex_light_unpack(uint word) {
    return unpackUnorm2x16(word);
}
