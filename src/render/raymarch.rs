//! Raymarch: the volume's proxy box, rays from the eye through the strands' optical depth,
//! shaded with Kajiya-Kay over the voxel's tangent distribution (shaders/raymarch/march.glsl).
//! The result goes into the linked list with its depth, so it sorts with strands (the hybrid
//! cross-fade) and other copies; or, when the frame has nothing to sort (one raymarched copy,
//! no strands: `FramePlan::direct_raymarch`), it is blended straight into the colour target,
//! or, where a voxel covers at least two pixels, into the coarse target with one ray per 2x2
//! pixels (`raymarch_scale.rs`), which the composite upsamples.
//!
//! Reads: frame uniforms, instances, density / tangent / transmittance / occupancy volumes,
//! the shadow map (ADSM: the same self-shadowing as the strands), scene depth. Writes: the
//! PPLL, or the colour or coarse target and the frame counters (direct).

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
use bytemuck::{Pod, Zeroable};

/// march.glsl's `RaymarchPush`.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Push {
    /// View pixels per ray along each axis.
    pixel_scale: u32,
}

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
        let layout = PipelineLayout::new(ctx, &descriptors, std::mem::size_of::<Push>() as u32, vk::ShaderStageFlags::FRAGMENT)?;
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
        pixel_scale: u32,
    ) -> Result<()> {
        let (instance_buffer, first, count) = instances;
        // Only the direct path marches coarse (the linked list takes a fragment per pixel).
        let coarse = direct && pixel_scale > 1;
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
            uses.push(image(if coarse { &targets.coarse_raymarch } else { &targets.color }, Use::ColorAttachment));
            uses.push(buffer(&targets.counters, Use::StorageWrite(Stage::Fragment)));
        } else {
            uses.extend(pool.uses(Use::StorageWrite(Stage::Fragment)));
        }
        frame.pass("raymarch", &uses, |ctx, cmd| {
            // The coarse target starts transparent each frame; the colour target keeps what
            // the frame drew before.
            let (extent, view, load) = if coarse {
                (targets.coarse_extent(), targets.coarse_raymarch.view, vk::AttachmentLoadOp::CLEAR)
            } else {
                (targets.extent(), targets.color.view, vk::AttachmentLoadOp::LOAD)
            };
            let color = [vk::RenderingAttachmentInfo::default()
                .image_view(view)
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(load)
                .store_op(vk::AttachmentStoreOp::STORE)
                .clear_value(vk::ClearValue { color: vk::ClearColorValue { float32: [0.0; 4] } })];
            // The direct path draws the whole view in one tile.
            let scissor = if coarse { vk::Rect2D { offset: vk::Offset2D::default(), extent } } else { tile };
            let mut rendering = vk::RenderingInfo::default()
                .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent })
                .layer_count(1);
            if direct {
                rendering = rendering.color_attachments(&color);
            }
            let device = &ctx.device;
            // SAFETY: `cmd` is recording; the colour or coarse target (direct) is in the layout
            // the pass declared, and the linked-list scope has no attachments.
            unsafe { device.cmd_begin_rendering(cmd, &rendering) };
            set_viewport_scissor(device, cmd, extent, scissor);
            let pipeline = if direct { &self.direct } else { &self.listed };
            pipeline.bind(ctx, cmd, &self.descriptors);
            pipeline.push(ctx, cmd, bytemuck::bytes_of(&Push { pixel_scale: if coarse { pixel_scale } else { 1 } }));
            // SAFETY: inside the scope with the pipeline bound; 36 vertices make the box.
            unsafe {
                device.cmd_draw(cmd, 36, count, 0, first);
                device.cmd_end_rendering(cmd);
            }
        })
    }
}

