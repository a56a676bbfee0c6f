//! The per-pixel linked list (PPLL): its pool of nodes, sized to the scene (the resolve pass
//! that sorts it is `resolve.rs`).
//!
//! The pool starts from an estimate (or `ppll_nodes`), the fragment counter is read back
//! every frame, a frame that overflowed grows the pool and is rendered again, and the pool
//! shrinks when the need stays well below capacity. A node is one 16-byte rgba32ui texel of
//! a storage image `PPLL_NODES_ROW_NODES` wide, with as many rows as the pool needs (at most
//! the device's `maxImageDimension2D`). A reallocation builds the new image before dropping
//! the old one, so a failure leaves the pool as it was.
//!
//! The clear pass writes: heads (to "end of list"), counter (to zero).

use super::graph::{buffer, image, FrameRecorder, Resource, Use};
use crate::gpu::{Buffer, DescriptorSet, GpuContext, Image};
use crate::shader_interface::{binding, ppll_counter, PPLL_NODES_ROW_NODES, PPLL_NODE_WORDS};
use anyhow::{bail, Result};
use ash::vk;
use gpu_allocator::MemoryLocation;

pub const NODE_BYTES: u64 = PPLL_NODE_WORDS as u64 * 4;
pub const HEADS_FORMAT: vk::Format = vk::Format::R32_UINT;
pub const NODES_FORMAT: vk::Format = vk::Format::R32G32B32A32_UINT;
const ROW_NODES: u64 = PPLL_NODES_ROW_NODES as u64;
/// The smallest pool worth having (also the granularity of growth: whole rows).
const MIN_NODES: u64 = 1 << 16;
const _: () = assert!(MIN_NODES.is_multiple_of(ROW_NODES));
/// Frames the need must stay under a quarter of capacity before the pool shrinks.
const SHRINK_AFTER_FRAMES: u32 = 8;

/// The node pool and the list heads.
pub struct PpllPool {
    pub heads: Image,
    pub counter: Buffer,
    pub nodes: Image,
    pub capacity: u64,
    pub grows: u32,
    pub shrinks: u32,
    /// Bumped on every reallocation, so owners know to rebind and forget old handles.
    pub generation: u32,
    /// Horizontal screen tiles a frame is rendered in (1 unless the largest pool is too small).
    pub tiles: u32,
    low_frames: u32,
}

/// The reference's fixed allocation for comparison: 32 nodes of 12 bytes per pixel + heads.
pub fn reference_bytes(width: u32, height: u32) -> u64 {
    let pixels = width as u64 * height as u64;
    pixels * 32 * 12 + pixels * 4
}

fn round_up(n: u64, to: u64) -> u64 {
    n.div_ceil(to) * to
}

impl PpllPool {
    pub fn new(ctx: &GpuContext, width: u32, height: u32, nodes: u64) -> Result<PpllPool> {
        let heads = Image::new(
            ctx,
            "ppll heads",
            vk::Extent3D { width, height, depth: 1 },
            HEADS_FORMAT,
            vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_DST,
        )?;
        let counter = Buffer::new(
            ctx,
            "ppll counter",
            4 * ppll_counter::SLOTS as u64,
            vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuOnly,
        )?;
        let (node_image, capacity) = Self::node_image(ctx, nodes)?;
        let mut pool = PpllPool {
            heads,
            counter,
            nodes: node_image,
            capacity,
            grows: 0,
            shrinks: 0,
            generation: 1,
            tiles: 1,
            low_frames: 0,
        };
        // A first estimate beyond the largest pool: start in tiles.
        pool.tiles = nodes.div_ceil(pool.capacity).clamp(1, height.max(1) as u64) as u32;
        Ok(pool)
    }

    /// The most nodes the pool may hold on this device (whole rows of the node image, in one
    /// allocation).
    pub fn max_nodes(ctx: &GpuContext) -> u64 {
        let image = ROW_NODES * ctx.properties.limits.max_image_dimension2_d as u64;
        let allocation = ctx.max_allocation_size.min(ctx.shared.pool_cap_bytes()) / NODE_BYTES;
        // Node indices are 32-bit and 0xffffffff marks the end of a list.
        let nodes = image.min(allocation).min(u32::MAX as u64 - 1);
        (nodes / ROW_NODES * ROW_NODES).max(ROW_NODES)
    }

    /// Nodes the pool holds when asked for `nodes`: rounded up, capped at `max_nodes`.
    pub fn capacity_for(ctx: &GpuContext, nodes: u64) -> u64 {
        round_up(nodes.max(MIN_NODES), MIN_NODES).min(Self::max_nodes(ctx))
    }

    /// A node image for `nodes` (rounded): the image and the nodes it holds.
    fn node_image(ctx: &GpuContext, nodes: u64) -> Result<(Image, u64)> {
        let capacity = Self::capacity_for(ctx, nodes);
        let extent = vk::Extent3D { width: ROW_NODES as u32, height: (capacity / ROW_NODES) as u32, depth: 1 };
        let image = Image::new(ctx, "ppll nodes", extent, NODES_FORMAT, vk::ImageUsageFlags::STORAGE)?;
        log::info!("ppll pool: {capacity} nodes ({} rows)", extent.height);
        Ok((image, capacity))
    }

    fn allocate(&mut self, ctx: &GpuContext, nodes: u64) -> Result<()> {
        // The new image first: if it fails the old one stays bound and valid.
        let (image, capacity) = Self::node_image(ctx, nodes)?;
        self.nodes = image;
        self.capacity = capacity;
        self.generation += 1;
        Ok(())
    }

    /// Bind heads, counter and nodes in `set`.
    pub fn bind(&self, set: &DescriptorSet) -> Result<()> {
        set.bind_storage_image(binding::PPLL_HEADS, &self.heads)?;
        set.bind_buffer(binding::PPLL_COUNTER, &self.counter)?;
        set.bind_storage_image(binding::PPLL_NODES, &self.nodes)
    }

    /// Every pool resource, used as `how` (the pass's declaration).
    pub fn uses(&self, how: Use) -> Vec<(Resource<'_>, Use)> {
        vec![image(&self.heads, how), buffer(&self.counter, how), image(&self.nodes, how)]
    }

    /// After a frame whose largest tile reserved `nodes` (its fragments and the compute
    /// rasterizer's unused chunk ends): grow the pool, or once it is as large as the device
    /// allows, split the view into more tiles (returns true: render the frame again); after a
    /// run of frames far below capacity, fewer tiles or a smaller pool.
    pub fn adapt(&mut self, ctx: &GpuContext, nodes: u64, height: u32) -> Result<bool> {
        if nodes > self.capacity {
            let max = Self::max_nodes(ctx);
            if self.capacity < max {
                let wanted = (nodes + nodes / 4).min(max);
                self.allocate(ctx, wanted)?;
                self.grows += 1;
            } else {
                // Bands of rows: a tile's fragments shrink with its share of the view.
                let tiles = (self.tiles as u64 * nodes).div_ceil(self.capacity) + 1;
                if tiles > height as u64 {
                    bail!(
                        "the linked list needs {nodes} nodes for one row of pixels, more than {} can hold ({}); lower strand_width",
                        ctx.device_name,
                        self.capacity
                    );
                }
                self.tiles = tiles as u32;
                log::info!("ppll: {nodes} nodes overflowed the largest pool; rendering in {} tiles", self.tiles);
            }
            self.low_frames = 0;
            return Ok(true);
        }
        if self.tiles > 1 {
            // Fewer tiles when the whole view would fit in them with room to spare.
            let fewer = (self.tiles as u64 * nodes * 5 / 4).div_ceil(self.capacity).max(1) as u32;
            if fewer < self.tiles {
                self.tiles = fewer;
            }
            return Ok(false);
        }
        if nodes < self.capacity / 4 && Self::capacity_for(ctx, nodes + nodes / 2) < self.capacity {
            self.low_frames += 1;
            if self.low_frames >= SHRINK_AFTER_FRAMES {
                self.allocate(ctx, nodes + nodes / 2)?;
                self.shrinks += 1;
                self.low_frames = 0;
            }
        } else {
            self.low_frames = 0;
        }
        Ok(false)
    }

    /// Between screen tiles: the counter back to zero (the next tile's pixels' heads are still
    /// "end of list": each tile only touches its own pixels).
    pub fn add_counter_reset(&self, frame: &mut FrameRecorder) -> Result<()> {
        frame.pass("ppll_clear", &[buffer(&self.counter, Use::TransferDst)], |ctx, cmd| {
            // SAFETY: `cmd` is recording; the counter is a transfer destination here.
            unsafe { ctx.device.cmd_fill_buffer(cmd, self.counter.raw, 0, vk::WHOLE_SIZE, 0) };
        })
    }

    /// Clear the heads to "end of list" and the counter to zero.
    pub fn add_clear(&self, frame: &mut FrameRecorder) -> Result<()> {
        let uses = [image(&self.heads, Use::TransferDst), buffer(&self.counter, Use::TransferDst)];
        frame.pass("ppll_clear", &uses, |ctx, cmd| {
            let end = vk::ClearColorValue { uint32: [u32::MAX; 4] };
            let range = crate::gpu::memory::full_range(vk::ImageAspectFlags::COLOR);
            // SAFETY: `cmd` is recording; both are in TRANSFER_DST (declared above).
            unsafe {
                ctx.device.cmd_clear_color_image(cmd, self.heads.raw, vk::ImageLayout::TRANSFER_DST_OPTIMAL, &end, &[range]);
                ctx.device.cmd_fill_buffer(cmd, self.counter.raw, 0, vk::WHOLE_SIZE, 0);
            }
        })
    }

    pub fn memory(&self) -> Vec<(&'static str, u64)> {
        vec![("ppll_heads", self.heads.bytes), ("ppll_nodes", self.capacity * NODE_BYTES)]
    }
}

/// Fragments the strands will produce, estimated from their projected lengths: each
/// segment leaves about (length + 1) × `coverage_width` fragments (the pixels its coverage
/// reaches: strand width + 1 with anti-aliasing), clipped to the view; a segment shorter than
/// a pixel about 2 × length × `coverage_width` (its band is half-open, so a strand's short
/// segments share their pixels rather than each adding a pixel's worth: far copies of a crowd
/// were overestimated up to 3.8x).
pub fn estimate_fragments(
    positions: &[[f32; 4]],
    indices: &[u32],
    view_proj: glam::Mat4,
    width: u32,
    height: u32,
    coverage_width: f32,
) -> u64 {
    let (w, h) = (width as f32, height as f32);
    let to_screen = |i: u32| {
        let p = positions[i as usize];
        let clip = view_proj * glam::Vec4::new(p[0], p[1], p[2], 1.0);
        (clip.w > 0.0).then(|| glam::Vec2::new((clip.x / clip.w + 1.0) * 0.5 * w, (clip.y / clip.w + 1.0) * 0.5 * h))
    };
    let mut total = 0.0f64;
    for pair in indices.chunks_exact(2) {
        let (Some(a), Some(b)) = (to_screen(pair[0]), to_screen(pair[1])) else { continue };
        let outside = (a.x < 0.0 && b.x < 0.0) || (a.y < 0.0 && b.y < 0.0) || (a.x > w && b.x > w) || (a.y > h && b.y > h);
        if outside {
            continue;
        }
        let d = (b - a).abs();
        let major = d.x.max(d.y);
        total += ((major + major.min(1.0)) * coverage_width) as f64;
    }
    total.ceil() as u64
}
