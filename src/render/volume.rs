//! The volume path's data: per-frame voxelization of the strands into a density volume
//! (strands per voxel, integer atomics) and a tangent volume (quantized sum, mean on read),
//! normalized into sampled volumes with a coarse occupancy grid for empty-space skipping;
//! and the light-transmittance volume (once per cell of 2³ or 4³ voxels per frame).
//!
//! voxelize reads: frame uniforms, hair positions / tangents / indices.
//!           writes: counts, tangent sums, info (cleared first), density, tangent, occupancy.
//! transmittance reads: frame uniforms, density. writes: transmittance.

use super::geometry::HairGeometry;
use super::graph::{buffer, image, FrameRecorder, Stage, Use};
use crate::gpu::pipeline;
use crate::gpu::{binding, sequential, Buffer, DescriptorSet, GpuContext, Image, Pipeline};
use crate::settings::{RenderSettings, Voxelization};
use anyhow::Result;
use ash::vk;
use glam::{UVec3, Vec3};
use gpu_allocator::MemoryLocation;

/// Voxels per side of an occupancy cell.
pub const OCCUPANCY_CELL: u32 = 8;
/// Density voxels per side of a transmittance cell: 2, or 4 for volumes over 128 voxels
/// along a side, so that a march per cell costs less than a march per shaded pixel
/// (cells³ × cell-steps against pixels × voxel-steps) while shadows stay smooth.
pub fn transmittance_cell(dims: UVec3) -> u32 {
    if dims.max_element() > 128 { 4 } else { 2 }
}
/// Largest automatic resolution along the longest side (the reference's fixed size).
pub const MAX_AUTO_RESOLUTION: u32 = 256;
pub const MIN_AUTO_RESOLUTION: u32 = 16;

/// Where the volume lies and how finely it is divided.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VolumeGrid {
    pub origin: Vec3,
    /// Edge of one (cubic) voxel, world units.
    pub voxel: f32,
    pub dims: UVec3,
}

impl VolumeGrid {
    /// A grid over `[min, max]` with `resolution` voxels along the longest side, plus one
    /// voxel of border on every side so trilinear filtering never clips the hair.
    pub fn around(min: Vec3, max: Vec3, resolution: u32) -> VolumeGrid {
        let extent = (max - min).max(Vec3::splat(1e-6));
        let inner = resolution.max(2) as f32;
        let voxel = extent.max_element() / inner;
        let dims = (extent / voxel).ceil().as_uvec3().max(UVec3::ONE) + UVec3::splat(2);
        VolumeGrid { origin: min - Vec3::splat(voxel), voxel, dims }
    }

    pub fn voxels(&self) -> u64 {
        self.dims.x as u64 * self.dims.y as u64 * self.dims.z as u64
    }

    /// (step in voxels, step count) for `raymarch_steps` (0: one sample per voxel).
    pub fn raymarch_step(&self, raymarch_steps: u32) -> (f32, u32) {
        let diagonal = self.dims.as_vec3().length();
        match raymarch_steps {
            0 => (1.0, diagonal.ceil() as u32 + 1),
            n => (diagonal / n as f32, n + 1),
        }
    }

    /// Fixed-point (1/64 voxel) coordinates of a world point, as the GPU computes them.
    pub fn to_fixed(&self, p: Vec3) -> [i32; 3] {
        let scale = 64.0 / self.voxel;
        let q = ((p - self.origin) * scale).floor();
        let limit = self.dims.as_ivec3() * 64 - 1;
        [0, 1, 2].map(|i| (q[i] as i32).clamp(0, limit[i]))
    }
}

/// The volume resolution for this view: about one voxel per two pixels of the hair's
/// projected size, within [16, 256]; or the setting when it is not 0.
pub fn choose_resolution(settings: &RenderSettings, radius: f32, distance: f32, fov_y: f32, height: u32) -> u32 {
    if settings.volume_resolution != 0 {
        return settings.volume_resolution;
    }
    let projected = radius * height as f32 / (distance.max(radius * 1e-3) * (fov_y * 0.5).tan());
    let wanted = (projected / 2.0).ceil() as u32;
    wanted.div_ceil(8).saturating_mul(8).clamp(MIN_AUTO_RESOLUTION, MAX_AUTO_RESOLUTION)
}

/// CPU reference of the segment walk (the exact sequence of voxels the GPU visits).
pub fn walk_segment(grid: &VolumeGrid, a: Vec3, b: Vec3, mut visit: impl FnMut([i32; 3])) {
    let (p0, p1) = (grid.to_fixed(a), grid.to_fixed(b));
    let mut v = p0.map(|c| c >> 6);
    let last = p1.map(|c| c >> 6);
    let d = [0, 1, 2].map(|i| p1[i] - p0[i]);
    let step = d.map(|x| x.signum());
    let den = d.map(|x| x.abs());
    let mut num = [0, 1, 2].map(|i| {
        let face = if step[i] > 0 { (v[i] + 1) * 64 } else { v[i] * 64 };
        (face - p0[i]).abs()
    });
    let remaining = (0..3).map(|i| (last[i] - v[i]).abs()).sum::<i32>();
    visit(v);
    for _ in 0..remaining {
        let mut axis: Option<usize> = None;
        for i in 0..3 {
            if den[i] == 0 || v[i] == last[i] {
                continue;
            }
            match axis {
                None => axis = Some(i),
                Some(a) if num[i] * den[a] < num[a] * den[i] => axis = Some(i),
                _ => {}
            }
        }
        let Some(a) = axis else { break };
        v[a] += step[a];
        num[a] += 64;
        visit(v);
    }
}

/// CPU reference voxelization: per-voxel counts (x fastest, then y, then z).
pub fn cpu_voxel_counts(grid: &VolumeGrid, positions: &[[f32; 4]], indices: &[u32], mode: Voxelization) -> Vec<u32> {
    let mut counts = vec![0u32; grid.voxels() as usize];
    let index = |v: [i32; 3]| ((v[2] as u32 * grid.dims.y + v[1] as u32) * grid.dims.x + v[0] as u32) as usize;
    let at = |i: u32| Vec3::new(positions[i as usize][0], positions[i as usize][1], positions[i as usize][2]);
    match mode {
        Voxelization::Segments => {
            for pair in indices.chunks_exact(2) {
                walk_segment(grid, at(pair[0]), at(pair[1]), |v| counts[index(v)] += 1);
            }
        }
        Voxelization::Vertices => {
            for p in positions {
                let v = grid.to_fixed(Vec3::new(p[0], p[1], p[2])).map(|c| c >> 6);
                counts[index(v)] += 1;
            }
        }
    }
    counts
}

/// The volumes for one grid.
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

fn volume_image(ctx: &GpuContext, name: &str, dims: UVec3, format: vk::Format, usage: vk::ImageUsageFlags) -> Result<Image> {
    // A 3D image even when one side is 1 voxel (depth 1 would make a 2D image).
    let extent = vk::Extent3D { width: dims.x, height: dims.y, depth: dims.z.max(2) };
    Image::new(ctx, name, extent, format, usage)
}

impl VolumeResources {
    pub fn new(ctx: &GpuContext, grid: VolumeGrid) -> Result<VolumeResources> {
        let mut grid = grid;
        grid.dims.z = grid.dims.z.max(2);
        let storage = vk::ImageUsageFlags::STORAGE;
        let sampled = vk::ImageUsageFlags::SAMPLED;
        let transfer = vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::TRANSFER_SRC;
        let counts = volume_image(ctx, "voxel counts", grid.dims, vk::Format::R32_UINT, storage | transfer)?;
        let sums_dims = UVec3::new(grid.dims.x * 3, grid.dims.y, grid.dims.z);
        let tangent_sums = volume_image(ctx, "voxel tangent sums", sums_dims, vk::Format::R32_SINT, storage | transfer)?;
        let info = Buffer::new(
            ctx,
            "volume info",
            16,
            vk::BufferUsageFlags::STORAGE_BUFFER | vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuOnly,
        )?;
        let density = volume_image(ctx, "density volume", grid.dims, vk::Format::R8_UNORM, storage | sampled)?;
        let tangent = volume_image(ctx, "tangent volume", grid.dims, vk::Format::R8G8B8A8_SNORM, storage | sampled)?;
        let cells = grid.dims.map(|d| d.div_ceil(OCCUPANCY_CELL));
        let occupancy = volume_image(ctx, "occupancy", cells, vk::Format::R32_UINT, storage | sampled | transfer)?;
        let cell = transmittance_cell(grid.dims);
        let cells = grid.dims.map(|d| d.div_ceil(cell).max(2));
        let transmittance = volume_image(ctx, "transmittance volume", cells, vk::Format::R8_UNORM, storage | sampled)?;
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

    pub fn destroy(&mut self, ctx: &GpuContext) {
        for image in [
            &mut self.counts,
            &mut self.tangent_sums,
            &mut self.density,
            &mut self.tangent,
            &mut self.occupancy,
            &mut self.transmittance,
        ] {
            image.destroy(ctx);
        }
        self.info.destroy(ctx);
        if let Some(b) = &mut self.counts_readback {
            b.destroy(ctx);
        }
    }

    /// Bind the sampled volumes at 16 (density), 17 (tangent), 18 (transmittance).
    pub fn write_sampled(&self, ctx: &GpuContext, set: &DescriptorSet, sampler: vk::Sampler) {
        let layout = vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL;
        let d = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;
        set.write_image(ctx, 16, d, self.density.view, layout, sampler);
        set.write_image(ctx, 17, d, self.tangent.view, layout, sampler);
        set.write_image(ctx, 18, d, self.transmittance.view, layout, sampler);
    }

    pub fn sampled_bindings(stages: vk::ShaderStageFlags) -> Vec<crate::gpu::Binding> {
        let d = vk::DescriptorType::COMBINED_IMAGE_SAMPLER;
        vec![binding(16, d, stages), binding(17, d, stages), binding(18, d, stages)]
    }

    pub fn sampled_uses(&self, stage: Stage) -> Vec<(super::graph::Resource<'_>, Use)> {
        vec![
            image(&self.density, Use::Sampled(stage)),
            image(&self.tangent, Use::Sampled(stage)),
            image(&self.transmittance, Use::Sampled(stage)),
        ]
    }
}

/// Trilinear, clamped to a transparent border: outside the volume there is no hair.
pub fn create_sampler(ctx: &GpuContext) -> Result<vk::Sampler> {
    let border = vk::SamplerAddressMode::CLAMP_TO_BORDER;
    Ok(unsafe {
        ctx.device.create_sampler(
            &vk::SamplerCreateInfo::default()
                .mag_filter(vk::Filter::LINEAR)
                .min_filter(vk::Filter::LINEAR)
                .address_mode_u(border)
                .address_mode_v(border)
                .address_mode_w(border)
                .border_color(vk::BorderColor::FLOAT_TRANSPARENT_BLACK),
            None,
        )?
    })
}

/// voxelize: clear, scatter (segments or vertices), build the sampled volumes.
pub struct VoxelizePass {
    segments: Pipeline,
    vertices: Pipeline,
    build: Pipeline,
    descriptors: DescriptorSet,
}

impl VoxelizePass {
    pub fn new(ctx: &GpuContext, geometry: &HairGeometry, uniforms: &Buffer, volume: &VolumeResources) -> Result<VoxelizePass> {
        use vk::DescriptorType as D;
        let c = vk::ShaderStageFlags::COMPUTE;
        // 0 frame, 1-3 positions / tangents / indices, 4 counts, 5 tangent sums, 6 info,
        // 7 density, 8 tangent, 9 occupancy.
        let kinds = [
            D::STORAGE_BUFFER,
            D::STORAGE_BUFFER,
            D::STORAGE_BUFFER,
            D::STORAGE_BUFFER,
            D::STORAGE_IMAGE,
            D::STORAGE_IMAGE,
            D::STORAGE_BUFFER,
            D::STORAGE_IMAGE,
            D::STORAGE_IMAGE,
            D::STORAGE_IMAGE,
        ];
        let descriptors = DescriptorSet::new(ctx, &sequential(&kinds, c))?;
        descriptors.write_buffer(ctx, 0, D::STORAGE_BUFFER, uniforms);
        descriptors.write_buffer(ctx, 1, D::STORAGE_BUFFER, &geometry.positions);
        descriptors.write_buffer(ctx, 2, D::STORAGE_BUFFER, &geometry.tangents);
        descriptors.write_buffer(ctx, 3, D::STORAGE_BUFFER, &geometry.indices);
        let layout = pipeline::layout(ctx, &[descriptors.layout], 0, vk::ShaderStageFlags::empty())?;
        let segments = pipeline::compute(ctx, "volume/voxelize_segments.comp", layout)?;
        let vertices = pipeline::compute(ctx, "volume/voxelize_vertices.comp", layout)?;
        let build = pipeline::compute(ctx, "volume/volume_build.comp", layout)?;
        let pass = VoxelizePass { segments, vertices, build, descriptors };
        pass.bind_volume(ctx, volume);
        Ok(pass)
    }

    pub fn bind_volume(&self, ctx: &GpuContext, volume: &VolumeResources) {
        use vk::DescriptorType as D;
        let g = vk::ImageLayout::GENERAL;
        let s = &self.descriptors;
        s.write_image(ctx, 4, D::STORAGE_IMAGE, volume.counts.view, g, vk::Sampler::null());
        s.write_image(ctx, 5, D::STORAGE_IMAGE, volume.tangent_sums.view, g, vk::Sampler::null());
        s.write_buffer(ctx, 6, D::STORAGE_BUFFER, &volume.info);
        s.write_image(ctx, 7, D::STORAGE_IMAGE, volume.density.view, g, vk::Sampler::null());
        s.write_image(ctx, 8, D::STORAGE_IMAGE, volume.tangent.view, g, vk::Sampler::null());
        s.write_image(ctx, 9, D::STORAGE_IMAGE, volume.occupancy.view, g, vk::Sampler::null());
    }

    pub fn add(
        &self,
        frame: &mut FrameRecorder,
        geometry: &HairGeometry,
        uniforms: &Buffer,
        volume: &VolumeResources,
        mode: Voxelization,
    ) -> Result<()> {
        let elements = match mode {
            Voxelization::Segments => geometry.segments as u32,
            Voxelization::Vertices => (geometry.positions.size / 16) as u32,
        };
        frame.begin_pass("voxelize")?;
        // The clear is part of the pass: every frame starts from an empty volume.
        frame.step(
            &[
                image(&volume.counts, Use::TransferDst),
                image(&volume.occupancy, Use::TransferDst),
                image(&volume.tangent_sums, Use::TransferDst),
                buffer(&volume.info, Use::TransferDst),
            ],
            |ctx, cmd| unsafe {
                let zero = vk::ClearColorValue { uint32: [0; 4] };
                let range = crate::gpu::memory::full_range(vk::ImageAspectFlags::COLOR);
                let dst = vk::ImageLayout::TRANSFER_DST_OPTIMAL;
                ctx.device.cmd_clear_color_image(cmd, volume.counts.raw, dst, &zero, &[range]);
                ctx.device.cmd_clear_color_image(cmd, volume.occupancy.raw, dst, &zero, &[range]);
                ctx.device.cmd_clear_color_image(cmd, volume.tangent_sums.raw, dst, &zero, &[range]);
                ctx.device.cmd_fill_buffer(cmd, volume.info.raw, 0, 4, 0);
                ctx.device.cmd_update_buffer(cmd, volume.info.raw, 4, bytemuck::bytes_of(&elements));
            },
        )?;
        let scatter = match mode {
            Voxelization::Segments => &self.segments,
            Voxelization::Vertices => &self.vertices,
        };
        frame.step(
            &[
                buffer(uniforms, Use::StorageRead(Stage::Compute)),
                buffer(&geometry.positions, Use::StorageRead(Stage::Compute)),
                buffer(&geometry.tangents, Use::StorageRead(Stage::Compute)),
                buffer(&geometry.indices, Use::StorageRead(Stage::Compute)),
                image(&volume.counts, Use::StorageWrite(Stage::Compute)),
                image(&volume.tangent_sums, Use::StorageWrite(Stage::Compute)),
                buffer(&volume.info, Use::StorageWrite(Stage::Compute)),
            ],
            |ctx, cmd| unsafe {
                let device = &ctx.device;
                device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, scatter.raw);
                device.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, scatter.layout, 0, &[self.descriptors.set], &[]);
                device.cmd_dispatch(cmd, elements.div_ceil(64), 1, 1);
            },
        )?;
        let dims = volume.grid.dims;
        frame.step(
            &[
                image(&volume.counts, Use::StorageRead(Stage::Compute)),
                image(&volume.tangent_sums, Use::StorageRead(Stage::Compute)),
                buffer(&volume.info, Use::StorageRead(Stage::Compute)),
                image(&volume.density, Use::StorageWrite(Stage::Compute)),
                image(&volume.tangent, Use::StorageWrite(Stage::Compute)),
                image(&volume.occupancy, Use::StorageWrite(Stage::Compute)),
            ],
            |ctx, cmd| unsafe {
                let device = &ctx.device;
                device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.build.raw);
                device.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, self.build.layout, 0, &[self.descriptors.set], &[]);
                device.cmd_dispatch(cmd, dims.x.div_ceil(4), dims.y.div_ceil(4), dims.z.div_ceil(4));
            },
        )?;
        if let Some(readback) = &volume.counts_readback {
            frame.step(&[image(&volume.counts, Use::TransferSrc), buffer(readback, Use::TransferDst)], |ctx, cmd| unsafe {
                let region = vk::BufferImageCopy::default()
                    .image_subresource(
                        vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1),
                    )
                    .image_extent(volume.counts.extent);
                ctx.device.cmd_copy_image_to_buffer(cmd, volume.counts.raw, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, readback.raw, &[region]);
            })?;
        }
        frame.end_pass()
    }

    pub fn destroy(&mut self, ctx: &GpuContext) {
        self.segments.destroy(ctx);
        unsafe {
            ctx.device.destroy_pipeline(self.vertices.raw, None);
            ctx.device.destroy_pipeline(self.build.raw, None);
        }
        self.descriptors.destroy(ctx);
    }
}

/// transmittance: (1 - alpha)^strands towards the light, once per 2³- or 4³-voxel cell.
pub struct TransmittancePass {
    pipeline: Pipeline,
    descriptors: DescriptorSet,
}

impl TransmittancePass {
    pub fn new(ctx: &GpuContext, uniforms: &Buffer, volume: &VolumeResources, sampler: vk::Sampler) -> Result<TransmittancePass> {
        use vk::DescriptorType as D;
        let c = vk::ShaderStageFlags::COMPUTE;
        let mut bindings = vec![binding(0, D::STORAGE_BUFFER, c), binding(7, D::STORAGE_IMAGE, c)];
        bindings.extend(VolumeResources::sampled_bindings(c));
        let descriptors = DescriptorSet::new(ctx, &bindings)?;
        descriptors.write_buffer(ctx, 0, D::STORAGE_BUFFER, uniforms);
        let layout = pipeline::layout(ctx, &[descriptors.layout], 0, vk::ShaderStageFlags::empty())?;
        let pipeline = pipeline::compute(ctx, "volume/transmittance.comp", layout)?;
        let pass = TransmittancePass { pipeline, descriptors };
        pass.bind_volume(ctx, volume, sampler);
        Ok(pass)
    }

    pub fn bind_volume(&self, ctx: &GpuContext, volume: &VolumeResources, sampler: vk::Sampler) {
        volume.write_sampled(ctx, &self.descriptors, sampler);
        // This pass writes the transmittance volume; its sampled slot gets the density instead.
        self.descriptors.write_image(
            ctx,
            18,
            vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            volume.density.view,
            vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            sampler,
        );
        self.descriptors.write_image(
            ctx,
            7,
            vk::DescriptorType::STORAGE_IMAGE,
            volume.transmittance.view,
            vk::ImageLayout::GENERAL,
            vk::Sampler::null(),
        );
    }

    pub fn add(&self, frame: &mut FrameRecorder, uniforms: &Buffer, volume: &VolumeResources) -> Result<()> {
        let uses = [
            buffer(uniforms, Use::StorageRead(Stage::Compute)),
            image(&volume.density, Use::Sampled(Stage::Compute)),
            image(&volume.transmittance, Use::StorageWrite(Stage::Compute)),
        ];
        let e = volume.transmittance.extent;
        frame.pass("transmittance", &uses, |ctx, cmd| unsafe {
            let device = &ctx.device;
            device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline.raw);
            device.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline.layout, 0, &[self.descriptors.set], &[]);
            device.cmd_dispatch(cmd, e.width.div_ceil(4), e.height.div_ceil(4), e.depth.div_ceil(4));
        })
    }

    pub fn destroy(&mut self, ctx: &GpuContext) {
        self.pipeline.destroy(ctx);
        self.descriptors.destroy(ctx);
    }
}
