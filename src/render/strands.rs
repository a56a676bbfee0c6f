//! Strand rasterization: hair as a line list, depth-tested, Kajiya-Kay shaded.
//!
//! Reads: frame uniforms, hair positions / tangents / colours / indices.
//! Writes: the hair colour target (cleared to transparent) and depth (cleared to 1).

use super::geometry::HairGeometry;
use super::graph::{buffer, image, FrameRecorder, Stage, Use};
use super::targets::{Targets, COLOR_FORMAT, DEPTH_FORMAT};
use crate::gpu::pipeline::{self, GraphicsDesc};
use crate::gpu::{binding, Buffer, DescriptorSet, GpuContext, Pipeline};
use anyhow::Result;
use ash::vk;

pub struct StrandPass {
    pipeline: Pipeline,
    descriptors: DescriptorSet,
}

impl StrandPass {
    pub fn new(ctx: &GpuContext, geometry: &HairGeometry, uniforms: &Buffer) -> Result<StrandPass> {
        use vk::DescriptorType as D;
        use vk::ShaderStageFlags as S;
        let descriptors = DescriptorSet::new(
            ctx,
            &[
                binding(0, D::UNIFORM_BUFFER, S::VERTEX | S::FRAGMENT),
                binding(1, D::STORAGE_BUFFER, S::VERTEX),
                binding(2, D::STORAGE_BUFFER, S::VERTEX),
                binding(3, D::STORAGE_BUFFER, S::VERTEX),
            ],
        )?;
        descriptors.write_buffer(ctx, 0, D::UNIFORM_BUFFER, uniforms);
        descriptors.write_buffer(ctx, 1, D::STORAGE_BUFFER, &geometry.positions);
        descriptors.write_buffer(ctx, 2, D::STORAGE_BUFFER, &geometry.tangents);
        descriptors.write_buffer(ctx, 3, D::STORAGE_BUFFER, &geometry.colors);
        let layout = pipeline::layout(ctx, &[descriptors.layout], 0, S::empty())?;
        let pipeline = pipeline::graphics(
            ctx,
            &GraphicsDesc {
                vertex: "strands/strands.vert",
                fragment: "strands/strands.frag",
                topology: vk::PrimitiveTopology::LINE_LIST,
                color_formats: &[COLOR_FORMAT],
                depth_format: Some(DEPTH_FORMAT),
                depth_test: true,
                depth_write: true,
                blend: false,
            },
            layout,
        )?;
        Ok(StrandPass { pipeline, descriptors })
    }

    pub fn add(
        &self,
        frame: &mut FrameRecorder,
        targets: &Targets,
        geometry: &HairGeometry,
        uniforms: &Buffer,
        line_width: f32,
    ) -> Result<()> {
        let uses = [
            buffer(uniforms, Use::Uniform(Stage::Vertex)),
            buffer(&geometry.positions, Use::StorageRead(Stage::Vertex)),
            buffer(&geometry.tangents, Use::StorageRead(Stage::Vertex)),
            buffer(&geometry.colors, Use::StorageRead(Stage::Vertex)),
            buffer(&geometry.indices, Use::IndexInput),
            image(&targets.color, Use::ColorAttachment),
            image(&targets.depth, Use::DepthAttachment),
        ];
        frame.pass("strands", &uses, |ctx, cmd| unsafe {
            let extent = targets.extent();
            let color = [vk::RenderingAttachmentInfo::default()
                .image_view(targets.color.view)
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::STORE)
                .clear_value(vk::ClearValue { color: vk::ClearColorValue { float32: [0.0; 4] } })];
            let depth = vk::RenderingAttachmentInfo::default()
                .image_view(targets.depth.view)
                .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::CLEAR)
                .store_op(vk::AttachmentStoreOp::STORE)
                .clear_value(vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 1.0, stencil: 0 } });
            let rendering = vk::RenderingInfo::default()
                .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent })
                .layer_count(1)
                .color_attachments(&color)
                .depth_attachment(&depth);
            let device = &ctx.device;
            device.cmd_begin_rendering(cmd, &rendering);
            device.cmd_set_viewport(
                cmd,
                0,
                &[vk::Viewport {
                    x: 0.0,
                    y: 0.0,
                    width: extent.width as f32,
                    height: extent.height as f32,
                    min_depth: 0.0,
                    max_depth: 1.0,
                }],
            );
            device.cmd_set_scissor(cmd, 0, &[vk::Rect2D { offset: vk::Offset2D::default(), extent }]);
            device.cmd_set_line_width(cmd, line_width);
            device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline.raw);
            device.cmd_bind_descriptor_sets(
                cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.pipeline.layout,
                0,
                &[self.descriptors.set],
                &[],
            );
            device.cmd_bind_index_buffer(cmd, geometry.indices.raw, 0, vk::IndexType::UINT32);
            device.cmd_draw_indexed(cmd, geometry.index_count, 1, 0, 0, 0);
            device.cmd_end_rendering(cmd);
        })
    }

    pub fn destroy(&mut self, ctx: &GpuContext) {
        self.pipeline.destroy(ctx);
        self.descriptors.destroy(ctx);
    }
}
