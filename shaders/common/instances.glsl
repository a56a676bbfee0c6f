// The frame's hair instances: xyz offset, w level of detail (0 strands .. 1 volume). The
// rasterized ones come first, then the raymarched ones; draws pick theirs by firstInstance.
layout(set = 0, binding = BINDING_INSTANCES, std430) readonly buffer Instances { vec4 instances[]; };

// Ordered 4x4 dither threshold in (0, 1) for the per-pixel switch between the two paths.
float lod_dither_threshold(ivec2 pixel) {
    const int BAYER[16] = int[16](0, 8, 2, 10, 12, 4, 14, 6, 3, 11, 1, 9, 15, 7, 13, 5);
    return (float(BAYER[(pixel.y & 3) * 4 + (pixel.x & 3)]) + 0.5) / 16.0;
}
