//! Shadow map: the strands from the light, depth only, for approximate deep shadows. One map
//! per frame (`ShadowMap`); every hair style draws into it (and so do the meshes, see
//! `meshes.rs`), so styles and meshes shadow each other.
//!
//! Reads: frame uniforms, hair positions and indices. Writes: the shadow map (cleared to 1 by
//! the first draw of the frame).

use super::geometry::HairGeometry;
use super::graph::{buffer, image, FrameRecorder, Stage, Use};
use crate::gpu::pipeline::{self, GraphicsDesc};
use crate::gpu::{binding, Buffer, DescriptorSet, GpuContext, Image, Pipeline};
use anyhow::Result;
use ash::vk;

pub const SHADOW_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// The light's depth map and the sampler the ADSM lookups use.
pub struct ShadowMap {
    pub map: Image,
    pub sampler: vk::Sampler,
}

impl ShadowMap {
    pub fn new(ctx: &GpuContext, size: u32) -> Result<ShadowMap> {
        let map = Image::new(
            ctx,
            "shadow map",
            vk::Extent3D { width: size, height: size, depth: 1 },
            SHADOW_FORMAT,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | vk::ImageUsageFlags::SAMPLED,
        )?;
        // Nearest taps: the ADSM filter does its own (Gaussian) filtering; outside the map is lit.
        let sampler = unsafe {
            ctx.device.create_sampler(
                &vk::SamplerCreateInfo::default()
                    .mag_filter(vk::Filter::NEAREST)
                    .min_filter(vk::Filter::NEAREST)
                    .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_BORDER)
                    .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_BORDER)
                    .border_color(vk::BorderColor::FLOAT_OPAQUE_WHITE),
                None,
            )?
        };
        Ok(ShadowMap { map, sampler })
    }

    pub fn size(&self) -> u32 {
        self.map.extent.width
    }

    pub fn memory(&self) -> Vec<(&'static str, u64)> {
        vec![("shadow_map", self.map.bytes)]
    }

    /// Begin depth rendering into the map: cleared by the frame's first draw, kept after.
    pub fn begin_rendering(&self, ctx: &GpuContext, cmd: vk::CommandBuffer, clear: bool) {
        let extent = self.map.extent_2d();
        let depth = vk::RenderingAttachmentInfo::default()
            .image_view(self.map.view)
            .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(if clear { vk::AttachmentLoadOp::CLEAR } else { vk::AttachmentLoadOp::LOAD })
            .store_op(vk::AttachmentStoreOp::STORE)
            .clear_value(vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 1.0, stencil: 0 } });
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent })
            .layer_count(1)
            .depth_attachment(&depth);
        unsafe { ctx.device.cmd_begin_rendering(cmd, &rendering) };
        super::strands::set_viewport(&ctx.device, cmd, extent);
    }

    pub fn destroy(&mut self, ctx: &GpuContext) {
        self.map.destroy(ctx);
        unsafe { ctx.device.destroy_sampler(self.sampler, None) };
    }
}

/// A depth-only pipeline into the shadow map (strands as lines, meshes as triangles).
pub fn shadow_desc(vertex: &str, topology: vk::PrimitiveTopology) -> GraphicsDesc<'_> {
    GraphicsDesc {
        vertex,
        fragment: None,
        topology,
        color_formats: &[],
        depth_format: Some(SHADOW_FORMAT),
        depth_test: true,
        depth_write: true,
        blend: false,
    }
}

/// Draws one hair style into the shadow map.
pub struct ShadowMapPass {
    pipeline: Pipeline,
    descriptors: DescriptorSet,
}

impl ShadowMapPass {
    pub fn new(ctx: &GpuContext, geometry: &HairGeometry, uniforms: &Buffer, instances: &Buffer) -> Result<ShadowMapPass> {
        use vk::DescriptorType as D;
        use vk::ShaderStageFlags as S;
        let descriptors = DescriptorSet::new(
            ctx,
            &[binding(0, D::STORAGE_BUFFER, S::VERTEX), binding(1, D::STORAGE_BUFFER, S::VERTEX), binding(21, D::STORAGE_BUFFER, S::VERTEX)],
        )?;
        descriptors.write_buffer(ctx, 0, D::STORAGE_BUFFER, uniforms);
        descriptors.write_buffer(ctx, 1, D::STORAGE_BUFFER, &geometry.positions);
        descriptors.write_buffer(ctx, 21, D::STORAGE_BUFFER, instances);
        let layout = pipeline::layout(ctx, &[descriptors.layout], 0, S::empty())?;
        let pipeline = pipeline::graphics(ctx, &shadow_desc("shadow_map/shadow_map.vert", vk::PrimitiveTopology::LINE_LIST), layout)?;
        Ok(ShadowMapPass { pipeline, descriptors })
    }

    pub fn bind_instances(&self, ctx: &GpuContext, instances: &Buffer) {
        self.descriptors.write_buffer(ctx, 21, vk::DescriptorType::STORAGE_BUFFER, instances);
    }

    #[allow(clippy::too_many_arguments)]
    pub fn add(
        &self,
        frame: &mut FrameRecorder,
        map: &ShadowMap,
        geometry: &HairGeometry,
        uniforms: &Buffer,
        instances: (&Buffer, u32),
        line_width: f32,
        clear: bool,
    ) -> Result<()> {
        let (instance_buffer, instance_count) = instances;
        let uses = [
            buffer(instance_buffer, Use::StorageRead(Stage::Vertex)),
            buffer(uniforms, Use::StorageRead(Stage::Vertex)),
            buffer(&geometry.positions, Use::StorageRead(Stage::Vertex)),
            buffer(&geometry.indices, Use::IndexInput),
            image(&map.map, Use::DepthAttachment),
        ];
        frame.pass("shadow_map", &uses, |ctx, cmd| unsafe {
            map.begin_rendering(ctx, cmd, clear);
            let device = &ctx.device;
            device.cmd_set_line_width(cmd, line_width);
            device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline.raw);
            device.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline.layout, 0, &[self.descriptors.set], &[]);
            device.cmd_bind_index_buffer(cmd, geometry.indices.raw, 0, vk::IndexType::UINT32);
            device.cmd_draw_indexed(cmd, geometry.index_count, instance_count, 0, 0, 0);
            device.cmd_end_rendering(cmd);
        })
    }

    pub fn destroy(&mut self, ctx: &GpuContext) {
        self.pipeline.destroy(ctx);
        self.descriptors.destroy(ctx);
    }
}
