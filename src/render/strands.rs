//! Strand rasterization: hair as a line list, Kajiya-Kay shaded, ADSM shadowed, with
//! line-coverage anti-aliasing. Two variants:
//! - transparent (default): every fragment is appended to the per-pixel linked list; depth
//!   is tested (against opaque geometry) but not written;
//! - opaque (`transparency = off`): depth-tested and written, coverage blended unsorted.
//!
//! Reads: frame uniforms, hair positions / tangents / colours / indices, shadow map, depth.
//! Writes: the PPLL (heads, counter, nodes), or the colour target and depth when opaque.

use super::geometry::HairGeometry;
use super::graph::{buffer, image, FrameRecorder, Stage, Use};
use super::ppll::PpllPool;
use super::shadow_map::ShadowMap;
use super::targets::{Targets, COLOR_FORMAT, DEPTH_FORMAT};
use super::volume::VolumeResources;
use crate::gpu::pipeline::{self, GraphicsDesc};
use crate::gpu::{binding, Buffer, DescriptorSet, GpuContext, Pipeline};
use anyhow::Result;
use ash::vk;

pub struct StrandPass {
    opaque: Pipeline,
    transparent: Pipeline,
    descriptors: DescriptorSet,
}

pub fn set_viewport(device: &ash::Device, cmd: vk::CommandBuffer, extent: vk::Extent2D) {
    let viewport = vk::Viewport {
        x: 0.0,
        y: 0.0,
        width: extent.width as f32,
        height: extent.height as f32,
        min_depth: 0.0,
        max_depth: 1.0,
    };
    unsafe {
        device.cmd_set_viewport(cmd, 0, &[viewport]);
        device.cmd_set_scissor(cmd, 0, &[vk::Rect2D { offset: vk::Offset2D::default(), extent }]);
    }
}

impl StrandPass {
    pub fn new(
        ctx: &GpuContext,
        geometry: &HairGeometry,
        uniforms: &Buffer,
        instances: &Buffer,
        shadow: &ShadowMap,
        pool: &PpllPool,
        volume: &VolumeResources,
        sampler: vk::Sampler,
    ) -> Result<StrandPass> {
        use vk::DescriptorType as D;
        use vk::ShaderStageFlags as S;
        let mut bindings = vec![
            binding(0, D::STORAGE_BUFFER, S::VERTEX | S::FRAGMENT),
            binding(1, D::STORAGE_BUFFER, S::VERTEX),
            binding(2, D::STORAGE_BUFFER, S::VERTEX),
            binding(3, D::STORAGE_BUFFER, S::VERTEX),
            binding(4, D::COMBINED_IMAGE_SAMPLER, S::VERTEX),
            binding(21, D::STORAGE_BUFFER, S::VERTEX),
        ];
        bindings.extend(PpllPool::bindings(S::FRAGMENT));
        bindings.extend(VolumeResources::sampled_bindings(S::VERTEX));
        let descriptors = DescriptorSet::new(ctx, &bindings)?;
        descriptors.write_buffer(ctx, 0, D::STORAGE_BUFFER, uniforms);
        descriptors.write_buffer(ctx, 1, D::STORAGE_BUFFER, &geometry.positions);
        descriptors.write_buffer(ctx, 2, D::STORAGE_BUFFER, &geometry.tangents);
        descriptors.write_buffer(ctx, 3, D::STORAGE_BUFFER, &geometry.colors);
        descriptors.write_buffer(ctx, 21, D::STORAGE_BUFFER, instances);
        pool.write_descriptors(ctx, &descriptors);
        let layout = pipeline::layout(ctx, &[descriptors.layout], 0, S::empty())?;
        let mut desc = GraphicsDesc {
            vertex: "strands/strands.vert",
            fragment: Some("strands/strands.frag"),
            topology: vk::PrimitiveTopology::LINE_LIST,
            color_formats: &[COLOR_FORMAT],
            depth_format: Some(DEPTH_FORMAT),
            depth_test: true,
            depth_write: true,
            blend: true,
        };
        let opaque = pipeline::graphics(ctx, &desc, layout)?;
        desc.fragment = Some("strands/ppll_insert.frag");
        desc.color_formats = &[];
        desc.depth_write = false;
        desc.blend = false;
        let transparent = pipeline::graphics(ctx, &desc, layout)?;
        let pass = StrandPass { opaque, transparent, descriptors };
        pass.bind_shadow_map(ctx, shadow);
        pass.bind_volume(ctx, volume, sampler);
        Ok(pass)
    }

    pub fn bind_shadow_map(&self, ctx: &GpuContext, shadow: &ShadowMap) {
        self.descriptors.write_image(
            ctx,
            4,
            vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            shadow.map.view,
            vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL,
            shadow.sampler,
        );
    }

    pub fn bind_instances(&self, ctx: &GpuContext, instances: &Buffer) {
        self.descriptors.write_buffer(ctx, 21, vk::DescriptorType::STORAGE_BUFFER, instances);
    }

    pub fn bind_volume(&self, ctx: &GpuContext, volume: &VolumeResources, sampler: vk::Sampler) {
        volume.write_sampled(ctx, &self.descriptors, sampler);
    }

    pub fn bind_pool(&self, ctx: &GpuContext, pool: &PpllPool) {
        pool.write_descriptors(ctx, &self.descriptors);
    }

    #[allow(clippy::too_many_arguments)]
    pub fn add(
        &self,
        frame: &mut FrameRecorder,
        targets: &Targets,
        geometry: &HairGeometry,
        uniforms: &Buffer,
        instances: (&Buffer, u32),
        shadow: &ShadowMap,
        pool: &PpllPool,
        volume: &VolumeResources,
        transparent: bool,
        line_width: f32,
    ) -> Result<()> {
        let (instance_buffer, instance_count) = instances;
        let mut uses = vec![
            buffer(instance_buffer, Use::StorageRead(Stage::Vertex)),
            buffer(uniforms, Use::StorageRead(Stage::Vertex)),
            buffer(uniforms, Use::StorageRead(Stage::Fragment)),
            buffer(&geometry.positions, Use::StorageRead(Stage::Vertex)),
            buffer(&geometry.tangents, Use::StorageRead(Stage::Vertex)),
            buffer(&geometry.colors, Use::StorageRead(Stage::Vertex)),
            buffer(&geometry.indices, Use::IndexInput),
            image(&shadow.map, Use::Sampled(Stage::Vertex)),
        ];
        uses.extend(volume.sampled_uses(Stage::Vertex));
        if transparent {
            uses.push(image(&targets.depth, Use::DepthTest));
            uses.push(image(&pool.heads, Use::StorageWrite(Stage::Fragment)));
            uses.push(buffer(&pool.counter, Use::StorageWrite(Stage::Fragment)));
            uses.extend(pool.chunks.iter().map(|c| buffer(c, Use::StorageWrite(Stage::Fragment))));
        } else {
            uses.push(image(&targets.color, Use::ColorAttachment));
            uses.push(image(&targets.depth, Use::DepthAttachment));
        }
        frame.pass("strands", &uses, |ctx, cmd| unsafe {
            let extent = targets.extent();
            let color = [vk::RenderingAttachmentInfo::default()
                .image_view(targets.color.view)
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::LOAD)
                .store_op(vk::AttachmentStoreOp::STORE)];
            let depth = vk::RenderingAttachmentInfo::default()
                .image_view(targets.depth.view)
                .image_layout(if transparent {
                    vk::ImageLayout::DEPTH_READ_ONLY_OPTIMAL
                } else {
                    vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL
                })
                .load_op(vk::AttachmentLoadOp::LOAD)
                .store_op(if transparent { vk::AttachmentStoreOp::NONE } else { vk::AttachmentStoreOp::STORE });
            let mut rendering = vk::RenderingInfo::default()
                .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent })
                .layer_count(1)
                .depth_attachment(&depth);
            if !transparent {
                rendering = rendering.color_attachments(&color);
            }
            let device = &ctx.device;
            device.cmd_begin_rendering(cmd, &rendering);
            set_viewport(device, cmd, extent);
            device.cmd_set_line_width(cmd, line_width);
            let pipeline = if transparent { &self.transparent } else { &self.opaque };
            device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw);
            device.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.layout, 0, &[self.descriptors.set], &[]);
            device.cmd_bind_index_buffer(cmd, geometry.indices.raw, 0, vk::IndexType::UINT32);
            device.cmd_draw_indexed(cmd, geometry.index_count, instance_count, 0, 0, 0);
            device.cmd_end_rendering(cmd);
        })
    }

    pub fn destroy(&mut self, ctx: &GpuContext) {
        self.opaque.destroy(ctx);
        // Both pipelines share one layout; destroy it once.
        unsafe { ctx.device.destroy_pipeline(self.transparent.raw, None) };
        self.descriptors.destroy(ctx);
    }
}
