//! voxelize: clear, scatter (segments or vertices), build the sampled volumes.
//!
//! Reads: frame uniforms, hair positions / tangents / colours / indices.
//! Writes: lengths, moment sums, info, bricks (cleared first), density, moments, occupancy
//! (cleared first: the build writes only the bricks the strands touched); the host copy of the
//! lengths, the occupancy and the moments when one is kept.

use super::VolumeResources;
use crate::gpu::pipeline;
use crate::gpu::{Buffer, DescriptorSet, GpuContext, Pipeline, PipelineLayout, Shader};
use crate::render::geometry::{DrawCounts, HairGeometry};
use crate::render::graph::{buffer, image, FrameRecorder, Stage, Use};
use crate::settings::Voxelization;
use crate::shader_interface::{binding, SCATTER_SEGMENTS};
use anyhow::Result;
use ash::vk;

pub struct VoxelizePass {
    segments: Pipeline,
    vertices: Pipeline,
    build: Pipeline,
    descriptors: DescriptorSet,
}

impl VoxelizePass {
    pub fn new(ctx: &GpuContext, geometry: &HairGeometry, uniforms: &Buffer, volume: &VolumeResources) -> Result<VoxelizePass> {
        let segments = Shader::load("volume/voxelize_segments.comp")?;
        let vertices = Shader::load("volume/voxelize_vertices.comp")?;
        let build = Shader::load("volume/volume_build.comp")?;
        let descriptors = DescriptorSet::for_shaders(ctx, &[&segments, &vertices, &build])?;
        descriptors.bind_buffer(binding::FRAME, uniforms)?;
        geometry.bind_points(&descriptors)?;
        let layout = PipelineLayout::new(ctx, &descriptors, 0, vk::ShaderStageFlags::empty())?;
        let pass = VoxelizePass {
            segments: pipeline::compute(ctx, &segments, &layout)?,
            vertices: pipeline::compute(ctx, &vertices, &layout)?,
            build: pipeline::compute(ctx, &build, &layout)?,
            descriptors,
        };
        pass.bind_volume(volume)?;
        pass.descriptors.check_complete("voxelize")?;
        Ok(pass)
    }

    pub fn bind_volume(&self, volume: &VolumeResources) -> Result<()> {
        let s = &self.descriptors;
        s.bind_storage_image(binding::VOXEL_LENGTH, &volume.lengths)?;
        s.bind_storage_image(binding::VOXEL_MOMENTS, &volume.moment_sums)?;
        s.bind_buffer(binding::VOLUME_INFO, &volume.info)?;
        s.bind_buffer(binding::VOLUME_BRICKS, &volume.bricks)?;
        s.bind_storage_image(binding::DENSITY_OUT, &volume.density)?;
        s.bind_storage_image(binding::MOMENTS_A_OUT, &volume.moments_a)?;
        s.bind_storage_image(binding::MOMENTS_B_OUT, &volume.moments_b)?;
        s.bind_storage_image(binding::OCCUPANCY_OUT, &volume.occupancy)
    }

    /// Voxelize what `counts` draws of the style (its first strands).
    pub fn add(
        &self,
        frame: &mut FrameRecorder,
        geometry: &HairGeometry,
        counts: DrawCounts,
        uniforms: &Buffer,
        volume: &VolumeResources,
        mode: Voxelization,
    ) -> Result<()> {
        // Both modes take the segments: `vertices` leaves each one's length at its vertices.
        let _ = mode;
        let elements = counts.segments();
        frame.begin_pass("voxelize")?;
        // The clear is part of the pass: every build starts from an empty volume, and the
        // sampled volumes from empty space (density 0, isotropic moments) wherever the build
        // does not write.
        let bricks = super::resources::brick_count(&volume.grid);
        frame.step(
            &[
                image(&volume.lengths, Use::TransferDst),
                image(&volume.occupancy, Use::TransferDst),
                image(&volume.moment_sums, Use::TransferDst),
                image(&volume.density, Use::TransferDst),
                image(&volume.moments_a, Use::TransferDst),
                image(&volume.moments_b, Use::TransferDst),
                buffer(&volume.info, Use::TransferDst),
                buffer(&volume.bricks, Use::TransferDst),
            ],
            |ctx, cmd| {
                let zero = vk::ClearColorValue { uint32: [0; 4] };
                let isotropic = vk::ClearColorValue { float32: [1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0, 0.0] };
                let range = crate::gpu::memory::full_range(vk::ImageAspectFlags::COLOR);
                let dst = vk::ImageLayout::TRANSFER_DST_OPTIMAL;
                // SAFETY: `cmd` is recording; the images and buffers are in TRANSFER_DST.
                unsafe {
                    ctx.device.cmd_clear_color_image(cmd, volume.lengths.raw, dst, &zero, &[range]);
                    ctx.device.cmd_clear_color_image(cmd, volume.occupancy.raw, dst, &zero, &[range]);
                    ctx.device.cmd_clear_color_image(cmd, volume.moment_sums.raw, dst, &zero, &[range]);
                    ctx.device.cmd_clear_color_image(cmd, volume.density.raw, dst, &zero, &[range]);
                    ctx.device.cmd_clear_color_image(cmd, volume.moments_a.raw, dst, &isotropic, &[range]);
                    ctx.device.cmd_clear_color_image(cmd, volume.moments_b.raw, dst, &zero, &[range]);
                    ctx.device.cmd_update_buffer(cmd, volume.info.raw, 0, bytemuck::bytes_of(&elements));
                    // The header's count and pads, the flags and the list are zero; word 1 the
                    // brick count (ranges apart: no write-after-write within the step).
                    ctx.device.cmd_fill_buffer(cmd, volume.bricks.raw, 0, 4, 0);
                    ctx.device.cmd_update_buffer(cmd, volume.bricks.raw, 4, bytemuck::bytes_of(&bricks));
                    ctx.device.cmd_fill_buffer(cmd, volume.bricks.raw, 8, volume.bricks.size - 8, 0);
                }
            },
        )?;
        let scatter = match mode {
            Voxelization::Segments => &self.segments,
            Voxelization::Vertices => &self.vertices,
        };
        frame.step(
            &[
                buffer(uniforms, Use::StorageRead(Stage::Compute)),
                buffer(&geometry.positions, Use::Sampled(Stage::Compute)),
                buffer(&geometry.tangents, Use::Sampled(Stage::Compute)),
                buffer(&geometry.colors, Use::Sampled(Stage::Compute)),
                buffer(&geometry.indices, Use::Sampled(Stage::Compute)),
                image(&volume.lengths, Use::StorageWrite(Stage::Compute)),
                image(&volume.moment_sums, Use::StorageWrite(Stage::Compute)),
                buffer(&volume.info, Use::StorageRead(Stage::Compute)),
                buffer(&volume.bricks, Use::StorageWrite(Stage::Compute)),
            ],
            |ctx, cmd| {
                scatter.bind(ctx, cmd, &self.descriptors);
                // SCATTER_SEGMENTS consecutive segments per invocation.
                scatter.dispatch_linear(ctx, cmd, elements.div_ceil(SCATTER_SEGMENTS));
            },
        )?;
        frame.step(
            &[
                image(&volume.lengths, Use::StorageRead(Stage::Compute)),
                image(&volume.moment_sums, Use::StorageRead(Stage::Compute)),
                buffer(&volume.bricks, Use::StorageRead(Stage::Compute)),
                image(&volume.density, Use::StorageWrite(Stage::Compute)),
                image(&volume.moments_a, Use::StorageWrite(Stage::Compute)),
                image(&volume.moments_b, Use::StorageWrite(Stage::Compute)),
                image(&volume.occupancy, Use::StorageWrite(Stage::Compute)),
            ],
            |ctx, cmd| {
                self.build.bind(ctx, cmd, &self.descriptors);
                // A workgroup per brick at a time; the list's length is known on the GPU only.
                let groups = bricks.min(crate::shader_interface::BUILD_GROUPS);
                let side = self.build.local_size;
                self.build.dispatch(ctx, cmd, [groups * side[0], side[1], side[2]]);
            },
        )?;
        if let Some(readback) = &volume.counts_readback {
            let layout = volume.readback_layout();
            let mut uses: Vec<_> = layout.iter().map(|(source, _, _)| image(source, Use::TransferSrc)).collect();
            uses.push(buffer(readback, Use::TransferDst));
            frame.step(&uses, |ctx, cmd| {
                let layers = vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
                for (source, at, _) in layout {
                    let region = vk::BufferImageCopy::default().buffer_offset(at).image_subresource(layers).image_extent(source.extent);
                    // SAFETY: `cmd` is recording; the image is in TRANSFER_SRC and the buffer
                    // holds every image of the layout packed (`keep_counts`).
                    unsafe { ctx.device.cmd_copy_image_to_buffer(cmd, source.raw, vk::ImageLayout::TRANSFER_SRC_OPTIMAL, readback.raw, &[region]) };
                }
            })?;
        }
        frame.end_pass()
    }
}
