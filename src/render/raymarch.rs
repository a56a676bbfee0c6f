//! Raymarch: the volume's proxy box, rays from the eye through the strands' optical depth,
//! shaded with Kajiya-Kay over the voxel's tangent distribution (shaders/raymarch/march.glsl).
//! The result goes into the linked list with its depth, so it sorts with strands (the hybrid
//! cross-fade) and other copies; or, when the frame has nothing to sort (one raymarched copy,
//! no strands: `FramePlan::direct_raymarch`), it is blended straight into the colour target.
//!
//! Reads: frame uniforms, instances, density / tangent / transmittance / occupancy volumes,
//! the shadow map (ADSM: the same self-shadowing as the strands), scene depth. Writes: the
//! PPLL, or the colour target and the frame counters (direct).

use super::draw::set_viewport_scissor;
use super::graph::{buffer, image, FrameRecorder, Stage, Use};
use super::ppll::PpllPool;
use super::shadow_map::ShadowMap;
use super::targets::{Targets, COLOR_FORMAT};
use super::volume::{VolumeResources, VolumeSamplers};
use crate::gpu::pipeline::{self, GraphicsDesc};
use crate::gpu::{Buffer, DescriptorSet, GpuContext, Pipeline, PipelineLayout, Shader};
use crate::shader_interface::binding;
use anyhow::Result;
use ash::vk;

pub struct RaymarchPass {
    /// Into the linked list (no attachments).
    listed: Pipeline,
    /// Blended into the colour target.
    direct: Pipeline,
    descriptors: DescriptorSet,
}

impl RaymarchPass {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        ctx: &GpuContext,
        uniforms: &Buffer,
        targets: &Targets,
        instances: &Buffer,
        pool: &PpllPool,
        shadow: &ShadowMap,
        volume: &VolumeResources,
        samplers: &VolumeSamplers,
    ) -> Result<RaymarchPass> {
        let vertex = Shader::load("raymarch/proxy_box.vert")?;
        let fragment = Shader::load("raymarch/raymarch.frag")?;
        let direct_fragment = Shader::load("raymarch/raymarch_direct.frag")?;
        let descriptors = DescriptorSet::for_shaders(ctx, &[&vertex, &fragment, &direct_fragment])?;
        descriptors.bind_buffer(binding::FRAME, uniforms)?;
        descriptors.bind_buffer(binding::INSTANCES, instances)?;
        descriptors.bind_sampled(binding::SCENE_DEPTH, &targets.depth, ctx.nearest_sampler())?;
        descriptors.bind_buffer(binding::COUNTERS, &targets.counters)?;
        let layout = PipelineLayout::new(ctx, &descriptors, 0, vk::ShaderStageFlags::empty())?;
        let mut desc = GraphicsDesc {
            vertex: &vertex,
            fragment: Some(&fragment),
            topology: vk::PrimitiveTopology::TRIANGLE_LIST,
            color_formats: &[],
            depth_format: None,
            depth_test: false,
            depth_write: false,
            blend: false,
            cull: vk::CullModeFlags::FRONT,
        };
        let listed = pipeline::graphics(ctx, &desc, &layout)?;
        desc.fragment = Some(&direct_fragment);
        desc.color_formats = &[COLOR_FORMAT];
        desc.blend = true;
        let direct = pipeline::graphics(ctx, &desc, &layout)?;
        let pass = RaymarchPass { listed, direct, descriptors };
        pass.bind_pool(pool)?;
        pass.bind_shadow_map(shadow)?;
        pass.bind_volume(ctx, volume, samplers)?;
        pass.descriptors.check_complete("raymarch")?;
        Ok(pass)
    }

    pub fn bind_instances(&self, instances: &Buffer) -> Result<()> {
        self.descriptors.bind_buffer(binding::INSTANCES, instances)
    }

    pub fn bind_shadow_map(&self, shadow: &ShadowMap) -> Result<()> {
        shadow.bind(&self.descriptors)
    }

    pub fn bind_pool(&self, pool: &PpllPool) -> Result<()> {
        pool.bind(&self.descriptors)
    }

    pub fn bind_volume(&self, ctx: &GpuContext, volume: &VolumeResources, samplers: &VolumeSamplers) -> Result<()> {
        volume.bind_sampled(&self.descriptors, samplers)?;
        self.descriptors.bind_sampled(binding::OCCUPANCY, &volume.occupancy, ctx.nearest_sampler())
    }

    #[allow(clippy::too_many_arguments)]
    pub fn add(
        &self,
        frame: &mut FrameRecorder,
        targets: &Targets,
        uniforms: &Buffer,
        instances: (&Buffer, u32, u32),
        pool: &PpllPool,
        shadow: &ShadowMap,
        volume: &VolumeResources,
        tile: vk::Rect2D,
        direct: bool,
    ) -> Result<()> {
        let (instance_buffer, first, count) = instances;
        let mut uses = vec![
            buffer(uniforms, Use::StorageRead(Stage::Vertex)),
            buffer(uniforms, Use::StorageRead(Stage::Fragment)),
            buffer(instance_buffer, Use::StorageRead(Stage::Vertex)),
            buffer(instance_buffer, Use::StorageRead(Stage::Fragment)),
            image(&volume.occupancy, Use::Sampled(Stage::Fragment)),
            image(&targets.depth, Use::Sampled(Stage::Fragment)),
            image(&shadow.map, Use::Sampled(Stage::Fragment)),
        ];
        uses.extend(volume.sampled_uses(Stage::Fragment));
        if direct {
            uses.push(image(&targets.color, Use::ColorAttachment));
            uses.push(buffer(&targets.counters, Use::StorageWrite(Stage::Fragment)));
        } else {
            uses.extend(pool.uses(Use::StorageWrite(Stage::Fragment)));
        }
        frame.pass("raymarch", &uses, |ctx, cmd| {
            let extent = targets.extent();
            let color = [vk::RenderingAttachmentInfo::default()
                .image_view(targets.color.view)
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::LOAD)
                .store_op(vk::AttachmentStoreOp::STORE)];
            let mut rendering = vk::RenderingInfo::default()
                .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent })
                .layer_count(1);
            if direct {
                rendering = rendering.color_attachments(&color);
            }
            let device = &ctx.device;
            // SAFETY: `cmd` is recording; the colour target (direct) is in the layout the pass
            // declared, and the linked-list scope has no attachments.
            unsafe { device.cmd_begin_rendering(cmd, &rendering) };
            set_viewport_scissor(device, cmd, extent, tile);
            let pipeline = if direct { &self.direct } else { &self.listed };
            pipeline.bind(ctx, cmd, &self.descriptors);
            // SAFETY: inside the scope with the pipeline bound; 36 vertices make the box.
            unsafe {
                device.cmd_draw(cmd, 36, count, 0, first);
                device.cmd_end_rendering(cmd);
            }
        })
    }
}

