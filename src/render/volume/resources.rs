//! The volumes on one grid: the weighted strand length and tangent moments voxelization sums
//! into with integer atomics, the density and normalized moments built from them (sampled),
//! the occupancy grid (empty-space skipping) and the light-transmittance and AO volumes; plus
//! an optional host copy of the lengths.

use super::VolumeGrid;
use crate::gpu::{Buffer, DescriptorSet, GpuContext, Image, Owned};
use crate::render::graph::{image, Resource, Stage, Use};
use crate::shader_interface::{binding, OCCUPANCY_CELL};
use anyhow::Result;
use ash::vk;
use glam::UVec3;
use gpu_allocator::MemoryLocation;

pub struct VolumeResources {
    pub grid: VolumeGrid,
    /// Σ strand length × weight per voxel, fixed point (`LENGTH_FIXED_ONE` per voxel).
    pub lengths: Image,
    /// Σ length × weight × t tᵀ per half-resolution cell, six values side by side along x.
    pub moment_sums: Image,
    pub info: Buffer,
    /// The bricks the scatter touched (shaders/volume/bricks.glsl): a header, a flag per
    /// brick, the list.
    pub bricks: Buffer,
    /// The weighted length per voxel, in voxels (R16F).
    pub density: Image,
    /// Normalized tangent moments per half-resolution cell: xx, yy, zz, xy and xz, yz.
    pub moments_a: Image,
    pub moments_b: Image,
    pub occupancy: Image,
    pub transmittance: Image,
    pub ao: Image,
    /// A host-visible copy of the lengths, for tests and tools (only when asked for).
    pub counts_readback: Option<Buffer>,
}

/// Bricks (occupancy cells) of a grid.
pub fn brick_count(grid: &VolumeGrid) -> u32 {
    let b = grid.dims.map(|d| d.div_ceil(OCCUPANCY_CELL));
    b.x * b.y * b.z
}

/// The bricks buffer: a 16-byte header, then a flag and a list entry per brick.
pub fn brick_buffer_bytes(grid: &VolumeGrid) -> u64 {
    16 + 8 * brick_count(grid) as u64
}

/// One image the volume needs: (name, extent in texels, format, bytes per texel).
pub struct VolumeImage {
    pub name: &'static str,
    pub extent: UVec3,
    pub format: vk::Format,
    pub texel_bytes: u64,
}

impl VolumeImage {
    pub fn bytes(&self) -> u64 {
        self.extent.x as u64 * self.extent.y as u64 * self.extent.z as u64 * self.texel_bytes
    }
}

/// The images a grid needs, in the order `VolumeResources::new` makes them (the limit
/// checks size them before anything is allocated).
pub fn images_for(grid: &VolumeGrid) -> [VolumeImage; 8] {
    // A 3D image even when one side is 1 voxel (depth 1 would make a 2D image).
    let dims = UVec3::new(grid.dims.x, grid.dims.y, grid.dims.z.max(2));
    let half = dims.map(|d| d.div_ceil(2)).max(UVec3::new(1, 1, 2));
    let occupancy = dims.map(|d| d.div_ceil(OCCUPANCY_CELL)).max(UVec3::new(1, 1, 2));
    let lighting = dims.map(|d| d.div_ceil(grid.lighting_cell).max(2));
    [
        VolumeImage { name: "voxel lengths", extent: dims, format: vk::Format::R32_UINT, texel_bytes: 4 },
        VolumeImage { name: "voxel moment sums", extent: UVec3::new(half.x * crate::shader_interface::MOMENT_SUMS, half.y, half.z), format: vk::Format::R32_SINT, texel_bytes: 4 },
        VolumeImage { name: "density volume", extent: dims, format: vk::Format::R16_SFLOAT, texel_bytes: 2 },
        VolumeImage { name: "moments volume", extent: half, format: vk::Format::R16G16B16A16_SFLOAT, texel_bytes: 8 },
        VolumeImage { name: "moments volume (xz, yz)", extent: half, format: vk::Format::R16G16B16A16_SFLOAT, texel_bytes: 8 },
        VolumeImage { name: "occupancy", extent: occupancy, format: vk::Format::R32_UINT, texel_bytes: 4 },
        VolumeImage { name: "transmittance volume", extent: lighting, format: vk::Format::R8_UNORM, texel_bytes: 1 },
        VolumeImage { name: "ao volume", extent: lighting, format: vk::Format::R8_UNORM, texel_bytes: 1 },
    ]
}

impl VolumeResources {
    pub fn new(ctx: &GpuContext, grid: VolumeGrid) -> Result<VolumeResources> {
        let mut grid = grid;
        grid.dims.z = grid.dims.z.max(2);
        let storage = vk::ImageUsageFlags::STORAGE;
        let sampled = vk::ImageUsageFlags::SAMPLED;
        let transfer = vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::TRANSFER_SRC;
        // Density and moments are cleared before each build (which writes touched bricks only).
        let usages = [
            storage | transfer,
            storage | transfer,
            storage | sampled | transfer,
            storage | sampled | transfer,
            storage | sampled | transfer,
            storage | sampled | transfer,
            storage | sampled,
            storage | sampled,
        ];
        let mut made = Vec::with_capacity(8);
        for (desc, usage) in images_for(&grid).into_iter().zip(usages) {
            let e = desc.extent;
            made.push(Image::new(ctx, desc.name, vk::Extent3D { width: e.x, height: e.y, depth: e.z }, desc.format, usage)?);
        }
        let [lengths, moment_sums, density, moments_a, moments_b, occupancy, transmittance, ao] =
            <[Image; 8]>::try_from(made).map_err(|_| anyhow::anyhow!("eight volume images"))?;
        let info = Buffer::new(
            ctx,
            "volume info",
            16,
            vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuOnly,
        )?;
        let bricks = Buffer::new(
            ctx,
            "volume bricks",
            brick_buffer_bytes(&grid),
            vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuOnly,
        )?;
        Ok(VolumeResources { grid, lengths, moment_sums, info, bricks, density, moments_a, moments_b, occupancy, transmittance, ao, counts_readback: None })
    }

    pub fn memory(&self) -> Vec<(&'static str, u64)> {
        vec![
            ("voxel_lengths", self.lengths.bytes),
            ("voxel_moment_sums", self.moment_sums.bytes),
            ("density_volume", self.density.bytes),
            ("moments_volume", self.moments_a.bytes + self.moments_b.bytes),
            ("occupancy", self.occupancy.bytes),
            ("volume_bricks", self.bricks.size),
            ("transmittance_volume", self.transmittance.bytes),
            ("ao_volume", self.ao.bytes),
        ]
    }

    /// Bind whichever of the sampled volumes `set`'s shaders read: density and moments through
    /// `samplers.hair` (transparent outside: no hair there), transmittance and AO through
    /// `samplers.lighting` (clamped: the light outside the box is the light at its edge).
    pub fn bind_sampled(&self, set: &DescriptorSet, samplers: &VolumeSamplers) -> Result<()> {
        set.bind_sampled(binding::DENSITY, &self.density, samplers.hair.raw())?;
        set.bind_sampled(binding::MOMENTS_A, &self.moments_a, samplers.hair.raw())?;
        set.bind_sampled(binding::MOMENTS_B, &self.moments_b, samplers.hair.raw())?;
        set.bind_sampled(binding::TRANSMITTANCE, &self.transmittance, samplers.lighting.raw())?;
        set.bind_sampled(binding::AO_VOLUME, &self.ao, samplers.lighting.raw())
    }

    pub fn sampled_uses(&self, stage: Stage) -> Vec<(Resource<'_>, Use)> {
        vec![
            image(&self.density, Use::Sampled(stage)),
            image(&self.moments_a, Use::Sampled(stage)),
            image(&self.moments_b, Use::Sampled(stage)),
            image(&self.transmittance, Use::Sampled(stage)),
            image(&self.ao, Use::Sampled(stage)),
        ]
    }

    /// Keep (or stop keeping) a host-visible copy of the counts, the occupancy and the
    /// moments after every voxelization.
    pub fn keep_counts(&mut self, ctx: &GpuContext, keep: bool) -> Result<()> {
        let bytes = self.readback_layout().iter().map(|(_, at, size)| at + size).max().unwrap_or(0);
        match (&self.counts_readback, keep) {
            (Some(b), true) if b.size == bytes => {}
            (_, true) => {
                self.counts_readback =
                    Some(Buffer::new(ctx, "voxel counts readback", bytes, vk::BufferUsageFlags::TRANSFER_DST, MemoryLocation::GpuToCpu)?)
            }
            (_, false) => self.counts_readback = None,
        }
        Ok(())
    }

    /// What the readback holds, packed one after another: (image, offset, bytes).
    pub fn readback_layout(&self) -> [(&Image, u64, u64); 4] {
        let packed = |image: &Image, texel: u64| image.extent.width as u64 * image.extent.height as u64 * image.extent.depth as u64 * texel;
        // Each at a multiple of 16 bytes: a copy's offset is a multiple of its texel size.
        let after = |at: u64, bytes: u64| (at + bytes).next_multiple_of(16);
        let (lengths, occupancy, moments) = (packed(&self.lengths, 4), packed(&self.occupancy, 4), packed(&self.moments_a, 8));
        let occupancy_at = after(0, lengths);
        let a_at = after(occupancy_at, occupancy);
        [
            (&self.lengths, 0, lengths),
            (&self.occupancy, occupancy_at, occupancy),
            (&self.moments_a, a_at, moments),
            (&self.moments_b, after(a_at, moments), moments),
        ]
    }

    /// The fixed-point lengths of the last voxelization (x fastest), if a host copy is kept.
    pub fn counts(&self) -> Result<Option<Vec<u32>>> {
        self.read_back(0, self.grid.voxels() * 4)
    }

    /// The occupancy of the last build (one word per occupancy cell, x fastest, over the
    /// occupancy image's extent), if a host copy is kept.
    pub fn occupancy(&self) -> Result<Option<Vec<u32>>> {
        let (_, at, bytes) = self.readback_layout()[1];
        self.read_back(at, bytes)
    }

    /// The normalised tangent moments of the last build per half-resolution cell (x fastest,
    /// over the moments image's extent): xx, yy, zz, xy, xz, yz. If a host copy is kept.
    pub fn moments(&self) -> Result<Option<Vec<[f32; 6]>>> {
        let [_, _, (_, a_at, bytes), (_, b_at, _)] = self.readback_layout();
        let (Some(a), Some(b)) = (self.read_back(a_at, bytes)?, self.read_back(b_at, bytes)?) else { return Ok(None) };
        // Each cell: four half floats in two words.
        let halves = |w: &[u32]| [w[0] & 0xffff, w[0] >> 16, w[1] & 0xffff, w[1] >> 16].map(|h| half_to_f32(h as u16));
        Ok(Some(
            a.chunks_exact(2)
                .zip(b.chunks_exact(2))
                .map(|(a, b)| {
                    let (a, b) = (halves(a), halves(b));
                    [a[0], a[1], a[2], a[3], b[0], b[1]]
                })
                .collect(),
        ))
    }

    fn read_back(&self, offset: u64, bytes: u64) -> Result<Option<Vec<u32>>> {
        match &self.counts_readback {
            Some(b) => Ok(Some(bytemuck::cast_slice(&b.mapped()?[offset as usize..(offset + bytes) as usize]).to_vec())),
            None => Ok(None),
        }
    }
}

/// An IEEE half float's value (the moments images are R16G16B16A16_SFLOAT).
fn half_to_f32(h: u16) -> f32 {
    let sign = if h & 0x8000 != 0 { -1.0 } else { 1.0 };
    let exponent = ((h >> 10) & 0x1f) as i32;
    let mantissa = (h & 0x3ff) as f32;
    sign * match exponent {
        0 => mantissa * 2f32.powi(-24),
        31 if mantissa == 0.0 => f32::INFINITY,
        31 => f32::NAN,
        e => (1.0 + mantissa / 1024.0) * 2f32.powi(e - 15),
    }
}

/// The volumes' samplers: trilinear for both.
pub struct VolumeSamplers {
    /// Clamped to a transparent border: outside the volume there is no hair.
    pub hair: Owned<vk::Sampler>,
    /// Clamped to the edge: the lighting outside the box is the lighting at its edge.
    pub lighting: Owned<vk::Sampler>,
}

pub fn create_samplers(ctx: &GpuContext) -> Result<VolumeSamplers> {
    let make = |mode: vk::SamplerAddressMode, what: &str| {
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::LINEAR)
            .min_filter(vk::Filter::LINEAR)
            .address_mode_u(mode)
            .address_mode_v(mode)
            .address_mode_w(mode)
            .border_color(vk::BorderColor::FLOAT_TRANSPARENT_BLACK);
        // SAFETY: a valid create info.
        Owned::create(&ctx.shared, what, |d| unsafe { d.create_sampler(&info, None) })
    };
    Ok(VolumeSamplers {
        hair: make(vk::SamplerAddressMode::CLAMP_TO_BORDER, "the volume sampler")?,
        lighting: make(vk::SamplerAddressMode::CLAMP_TO_EDGE, "the volume lighting sampler")?,
    })
}
