// The bricks (occupancy cells, OCCUPANCY_CELL voxels a side) the scatter touched this build:
// a flag per brick, and the list of touched bricks in the order they were first touched. The
// build walks the list only, so an animated volume costs what its strands touch, not its grid.
layout(set = 0, binding = BINDING_VOLUME_BRICKS, std430) coherent buffer VolumeBricks {
    uint count;
    uint cells;
    uint pad0;
    uint pad1;
    // [0, cells): flags; [cells, 2 cells): the list.
    uint data[];
} bricks;

uvec3 brick_grid() {
    return (frame.volume_size.xyz + OCCUPANCY_CELL - 1u) / OCCUPANCY_CELL;
}

uint brick_of(ivec3 v) {
    uvec3 g = brick_grid();
    uvec3 b = uvec3(v) / OCCUPANCY_CELL;
    return (b.z * g.y + b.y) * g.x + b.x;
}

uvec3 brick_coords(uint b) {
    uvec3 g = brick_grid();
    return uvec3(b % g.x, (b / g.x) % g.y, b / (g.x * g.y));
}

// Called when voxel v receives its first length: list its brick once. The plain read first:
// most voxels lie in a brick listed already, and an atomic on the shared flag costs more.
void mark_brick(ivec3 v) {
    uint b = brick_of(v);
    if (bricks.data[b] == 0u && atomicOr(bricks.data[b], 1u) == 0u) {
        uint slot = atomicAdd(bricks.count, 1u);
        bricks.data[bricks.cells + slot] = b;
    }
}
