//! The volumes on one grid: atomic counts and tangent sums (voxelization's targets), the
//! normalized density and mean tangent (sampled), the occupancy grid (empty-space skipping)
//! and the light-transmittance volume; plus an optional host copy of the counts.

use super::{transmittance_cell, VolumeGrid};
use crate::gpu::{Buffer, DescriptorSet, GpuContext, Image};
use crate::render::graph::{image, Resource, Stage, Use};
use crate::shader_interface::{binding, OCCUPANCY_CELL};
use anyhow::Result;
use ash::vk;
use glam::UVec3;
use gpu_allocator::MemoryLocation;

pub struct VolumeResources {
    pub grid: VolumeGrid,
    pub counts: Image,
    pub tangent_sums: Image,
    pub info: Buffer,
    pub density: Image,
    pub tangent: Image,
    pub occupancy: Image,
    pub transmittance: Image,
    /// A host-visible copy of the counts, for tests and tools (only when asked for).
    pub counts_readback: Option<Buffer>,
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
pub fn images_for(grid: &VolumeGrid) -> [VolumeImage; 6] {
    // A 3D image even when one side is 1 voxel (depth 1 would make a 2D image).
    let dims = UVec3::new(grid.dims.x, grid.dims.y, grid.dims.z.max(2));
    let occupancy = dims.map(|d| d.div_ceil(OCCUPANCY_CELL)).max(UVec3::new(1, 1, 2));
    let cell = transmittance_cell(dims);
    let transmittance = dims.map(|d| d.div_ceil(cell).max(2));
    [
        VolumeImage { name: "voxel counts", extent: dims, format: vk::Format::R32_UINT, texel_bytes: 4 },
        VolumeImage { name: "voxel tangent sums", extent: UVec3::new(dims.x * 3, dims.y, dims.z), format: vk::Format::R32_SINT, texel_bytes: 4 },
        VolumeImage { name: "density volume", extent: dims, format: vk::Format::R8_UNORM, texel_bytes: 1 },
        VolumeImage { name: "tangent volume", extent: dims, format: vk::Format::R8G8B8A8_SNORM, texel_bytes: 4 },
        VolumeImage { name: "occupancy", extent: occupancy, format: vk::Format::R32_UINT, texel_bytes: 4 },
        VolumeImage { name: "transmittance volume", extent: transmittance, format: vk::Format::R8_UNORM, texel_bytes: 1 },
    ]
}

impl VolumeResources {
    pub fn new(ctx: &GpuContext, grid: VolumeGrid) -> Result<VolumeResources> {
        let mut grid = grid;
        grid.dims.z = grid.dims.z.max(2);
        let storage = vk::ImageUsageFlags::STORAGE;
        let sampled = vk::ImageUsageFlags::SAMPLED;
        let transfer = vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::TRANSFER_SRC;
        let usages = [storage | transfer, storage | transfer, storage | sampled, storage | sampled, storage | sampled | transfer, storage | sampled];
        let [counts, tangent_sums, density, tangent, occupancy, transmittance] = {
            let mut made = Vec::with_capacity(6);
            for (desc, usage) in images_for(&grid).into_iter().zip(usages) {
                let e = desc.extent;
                made.push(Image::new(ctx, desc.name, vk::Extent3D { width: e.x, height: e.y, depth: e.z }, desc.format, usage)?);
            }
            <[Image; 6]>::try_from(made).map_err(|_| anyhow::anyhow!("six volume images"))?
        };
        let info = Buffer::new(
            ctx,
            "volume info",
            16,
            vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuOnly,
        )?;
        Ok(VolumeResources { grid, counts, tangent_sums, info, density, tangent, occupancy, transmittance, counts_readback: None })
    }

    pub fn memory(&self) -> Vec<(&'static str, u64)> {
        vec![
            ("voxel_counts", self.counts.bytes),
            ("voxel_tangent_sums", self.tangent_sums.bytes),
            ("density_volume", self.density.bytes),
            ("tangent_volume", self.tangent.bytes),
            ("occupancy", self.occupancy.bytes),
            ("transmittance_volume", self.transmittance.bytes),
        ]
    }

    /// Bind whichever of the sampled volumes (density, tangent, transmittance) and the
    /// occupancy grid `set`'s shaders read.
    pub fn bind_sampled(&self, set: &DescriptorSet, sampler: vk::Sampler) -> Result<()> {
        for (slot, volume) in [(binding::DENSITY, &self.density), (binding::TANGENT_VOLUME, &self.tangent), (binding::TRANSMITTANCE, &self.transmittance)] {
            set.bind_sampled(slot, volume, sampler)?;
        }
        Ok(())
    }

    pub fn sampled_uses(&self, stage: Stage) -> Vec<(Resource<'_>, Use)> {
        vec![
            image(&self.density, Use::Sampled(stage)),
            image(&self.tangent, Use::Sampled(stage)),
            image(&self.transmittance, Use::Sampled(stage)),
        ]
    }

    /// Keep (or stop keeping) a host-visible copy of the counts after every voxelization.
    pub fn keep_counts(&mut self, ctx: &GpuContext, keep: bool) -> Result<()> {
        let bytes = self.grid.voxels() * 4;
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

    /// The counts of the last voxelization (x fastest), if a host copy is kept.
    pub fn counts(&self) -> Result<Option<Vec<u32>>> {
        match &self.counts_readback {
            Some(b) => Ok(Some(bytemuck::cast_slice(&b.mapped()?[..(self.grid.voxels() * 4) as usize]).to_vec())),
            None => Ok(None),
        }
    }
}

/// Trilinear, clamped to a transparent border: outside the volume there is no hair.
pub fn create_sampler(ctx: &GpuContext) -> Result<crate::gpu::Owned<vk::Sampler>> {
    let border = vk::SamplerAddressMode::CLAMP_TO_BORDER;
    let info = vk::SamplerCreateInfo::default()
        .mag_filter(vk::Filter::LINEAR)
        .min_filter(vk::Filter::LINEAR)
        .address_mode_u(border)
        .address_mode_v(border)
        .address_mode_w(border)
        .border_color(vk::BorderColor::FLOAT_TRANSPARENT_BLACK);
    // SAFETY: a valid create info.
    crate::gpu::Owned::create(&ctx.shared, "the volume sampler", |d| unsafe { d.create_sampler(&info, None) })
}
