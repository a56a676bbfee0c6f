#version 460
// A strand's texel holds its depth with probability `coverage`: a depth map stores a first
// occluder, not a fraction of one, so a faded tip or a translucent strand is drawn into as
// many texels as it stops light in. Drawn whole, the bear's short fur (a third of each strand
// fades) counted its tips as full occluders and its lit side went dark.
layout(location = 0) in float coverage;
layout(location = 1) flat in uint segment_seed;

// Wellons' lowbias32, as src/reference/sampling.rs's coins use.
uint lowbias32(uint x) {
    x ^= x >> 16;
    x *= 0x7feb352du;
    x ^= x >> 15;
    x *= 0x846ca68bu;
    x ^= x >> 16;
    return x;
}

void main() {
    uvec2 texel = uvec2(gl_FragCoord.xy);
    uint coin = lowbias32(lowbias32(segment_seed) ^ (texel.x | (texel.y << 16)));
    if (float(coin >> 8) * (1.0 / 16777216.0) >= coverage) discard;
}
