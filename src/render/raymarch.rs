//! Raymarch: the volume's proxy box, rays from the eye through the density until the
//! isosurface, shaded with the strands' Kajiya-Kay and the voxel tangent; the surface goes
//! into the linked list with its depth, so it sorts with strands (the hybrid cross-fade).
//!
//! Reads: frame uniforms, instances, density / tangent / transmittance / occupancy volumes,
//! scene depth. Writes: the PPLL.

use super::graph::{buffer, image, FrameRecorder, Stage, Use};
use super::ppll::PpllPool;
use super::targets::Targets;
use super::volume::VolumeResources;
use crate::gpu::pipeline::{self, GraphicsDesc};
use crate::gpu::{binding, Buffer, DescriptorSet, GpuContext, Pipeline};
use anyhow::Result;
use ash::vk;

pub struct RaymarchPass {
    pipeline: Pipeline,
    descriptors: DescriptorSet,
}

impl RaymarchPass {
    pub fn new(
        ctx: &GpuContext,
        uniforms: &Buffer,
        targets: &Targets,
        instances: &Buffer,
        pool: &PpllPool,
        volume: &VolumeResources,
        sampler: vk::Sampler,
    ) -> Result<RaymarchPass> {
        use vk::DescriptorType as D;
        use vk::ShaderStageFlags as S;
        let mut bindings = vec![
            binding(0, D::STORAGE_BUFFER, S::VERTEX | S::FRAGMENT),
            binding(21, D::STORAGE_BUFFER, S::VERTEX | S::FRAGMENT),
            binding(19, D::COMBINED_IMAGE_SAMPLER, S::FRAGMENT),
            binding(20, D::COMBINED_IMAGE_SAMPLER, S::FRAGMENT),
        ];
        bindings.extend(PpllPool::bindings(S::FRAGMENT));
        bindings.extend(VolumeResources::sampled_bindings(S::FRAGMENT));
        let descriptors = DescriptorSet::new(ctx, &bindings)?;
        descriptors.write_buffer(ctx, 0, D::STORAGE_BUFFER, uniforms);
        descriptors.write_buffer(ctx, 21, D::STORAGE_BUFFER, instances);
        descriptors.write_image(
            ctx,
            20,
            D::COMBINED_IMAGE_SAMPLER,
            targets.depth.view,
            vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            ctx.nearest_sampler,
        );
        let layout = pipeline::layout(ctx, &[descriptors.layout], 0, S::empty())?;
        let desc = GraphicsDesc {
            vertex: "raymarch/proxy_box.vert",
            fragment: Some("raymarch/raymarch.frag"),
            topology: vk::PrimitiveTopology::TRIANGLE_LIST,
            color_formats: &[],
            depth_format: None,
            depth_test: false,
            depth_write: false,
            blend: false,
        };
        let pipeline = pipeline::graphics_culled(ctx, &desc, layout, vk::CullModeFlags::FRONT)?;
        let pass = RaymarchPass { pipeline, descriptors };
        pass.bind_pool(ctx, pool);
        pass.bind_volume(ctx, volume, sampler);
        Ok(pass)
    }

    pub fn bind_instances(&self, ctx: &GpuContext, instances: &Buffer) {
        self.descriptors.write_buffer(ctx, 21, vk::DescriptorType::STORAGE_BUFFER, instances);
    }

    pub fn bind_pool(&self, ctx: &GpuContext, pool: &PpllPool) {
        pool.write_descriptors(ctx, &self.descriptors);
    }

    pub fn bind_volume(&self, ctx: &GpuContext, volume: &VolumeResources, sampler: vk::Sampler) {
        volume.write_sampled(ctx, &self.descriptors, sampler);
        self.descriptors.write_image(
            ctx,
            19,
            vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            volume.occupancy.view,
            vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            ctx.nearest_sampler,
        );
    }

    #[allow(clippy::too_many_arguments)]
    pub fn add(
        &self,
        frame: &mut FrameRecorder,
        targets: &Targets,
        uniforms: &Buffer,
        instances: (&Buffer, u32, u32),
        pool: &PpllPool,
        volume: &VolumeResources,
    ) -> Result<()> {
        let (instance_buffer, first, count) = instances;
        let mut uses = vec![
            buffer(uniforms, Use::StorageRead(Stage::Vertex)),
            buffer(uniforms, Use::StorageRead(Stage::Fragment)),
            buffer(instance_buffer, Use::StorageRead(Stage::Vertex)),
            buffer(instance_buffer, Use::StorageRead(Stage::Fragment)),
            image(&volume.occupancy, Use::Sampled(Stage::Fragment)),
            image(&targets.depth, Use::Sampled(Stage::Fragment)),
            image(&pool.heads, Use::StorageWrite(Stage::Fragment)),
            buffer(&pool.counter, Use::StorageWrite(Stage::Fragment)),
        ];
        uses.extend(volume.sampled_uses(Stage::Fragment));
        uses.extend(pool.chunks.iter().map(|c| buffer(c, Use::StorageWrite(Stage::Fragment))));
        frame.pass("raymarch", &uses, |ctx, cmd| unsafe {
            let extent = targets.extent();
            let rendering = vk::RenderingInfo::default()
                .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent })
                .layer_count(1);
            let device = &ctx.device;
            device.cmd_begin_rendering(cmd, &rendering);
            super::strands::set_viewport(device, cmd, extent);
            device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline.raw);
            device.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline.layout, 0, &[self.descriptors.set], &[]);
            device.cmd_draw(cmd, 36, count, 0, first);
            device.cmd_end_rendering(cmd);
        })
    }

    pub fn destroy(&mut self, ctx: &GpuContext) {
        self.pipeline.destroy(ctx);
        self.descriptors.destroy(ctx);
    }
}

