//! Raymarch: the volume's proxy box, rays from the eye through the strands' optical depth,
//! shaded with Kajiya-Kay over the voxel's tangent distribution (shaders/raymarch/march.glsl).
//! The result goes into the linked list with its depth, so it sorts with strands (the hybrid
//! cross-fade) and other copies; or, when the frame has nothing to sort (one raymarched copy,
//! no strands: `FramePlan::direct_raymarch`), it is blended straight into the colour target,
//! or, where a voxel covers at least two pixels, into the coarse target with one ray per 2x2
//! pixels (`raymarch_scale.rs`), which the composite upsamples. Into the linked list such a
//! copy also casts one ray per 2x2 pixels, upsampled the same way.
//!
//! Reads: frame uniforms, instances, density / tangent / transmittance / occupancy volumes,
//! the shadow map (ADSM: the same self-shadowing as the strands), scene depth. Writes: the
//! PPLL, or the colour or coarse target and the frame counters (direct). A copy marched
//! coarse into the linked list (`CoarseCopy`) marches alone into the coarse colour and depth
//! targets, which shaders/raymarch/coarse_link.comp upsamples into the PPLL.

use super::draw::set_viewport_scissor;
use super::graph::{buffer, image, FrameRecorder, Resource, Stage, Use};
use super::ppll::PpllPool;
use super::raymarch_scale::{CoarseCopy, RaymarchRange, COARSE_SCALE};
use super::shadow_map::ShadowMap;
use super::targets::{Targets, COARSE_DEPTH_FORMAT, COLOR_FORMAT};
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

/// coarse_link.comp's `LinkPush`: the view pixels linked, [x0, y0, x1, y1).
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct LinkPush {
    rect: [i32; 4],
}

pub struct RaymarchPass {
    /// Into the linked list (no attachments).
    listed: Pipeline,
    /// Blended into the colour target.
    direct: Pipeline,
    /// One copy into the coarse colour and depth targets, for `link`.
    coarse: Pipeline,
    /// The coarse targets, upsampled into the linked list.
    link: Pipeline,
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
        let coarse_fragment = Shader::load("raymarch/raymarch_coarse.frag")?;
        let link_shader = Shader::load("raymarch/coarse_link.comp")?;
        let descriptors = DescriptorSet::for_shaders(ctx, &[&vertex, &fragment, &direct_fragment, &coarse_fragment, &link_shader])?;
        descriptors.bind_storage_image(binding::COARSE_RAYMARCH, &targets.coarse_raymarch)?;
        descriptors.bind_storage_image(binding::COARSE_RAYMARCH_DEPTH, &targets.coarse_depth)?;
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
        desc.fragment = Some(&coarse_fragment);
        desc.color_formats = &[COLOR_FORMAT, COARSE_DEPTH_FORMAT];
        desc.blend = false;
        let coarse = pipeline::graphics(ctx, &desc, &layout)?;
        let link_layout = PipelineLayout::new(ctx, &descriptors, std::mem::size_of::<LinkPush>() as u32, vk::ShaderStageFlags::COMPUTE)?;
        let link = pipeline::compute(ctx, &link_shader, &link_layout)?;
        let pass = RaymarchPass { listed, direct, coarse, link, descriptors };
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
        instances: (&Buffer, &[RaymarchRange], &[CoarseCopy]),
        pool: &PpllPool,
        shadow: &ShadowMap,
        volume: &VolumeResources,
        tile: vk::Rect2D,
        direct: bool,
    ) -> Result<()> {
        let (instance_buffer, ranges, coarse_copies) = instances;
        // Only the direct path marches into the coarse target (one copy, one range).
        let coarse = direct && ranges.iter().any(|r| r.scale > 1);
        // The linked list's copies marched coarse, one at a time, after the others.
        let per_pixel = || ranges.iter().filter(move |r| direct || r.scale == 1);
        if per_pixel().next().is_none() {
            for copy in coarse_copies {
                self.add_coarse_copy(frame, targets, uniforms, instance_buffer, pool, shadow, volume, copy, tile)?;
            }
            return Ok(());
        }
        let mut uses = march_reads(targets, uniforms, instance_buffer, shadow, volume);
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
            let pipeline = if direct { &self.direct } else { &self.listed };
            pipeline.bind(ctx, cmd, &self.descriptors);
            // The direct path draws the whole coarse target in one tile.
            let scissor = if coarse { vk::Rect2D { offset: vk::Offset2D::default(), extent } } else { tile };
            set_viewport_scissor(device, cmd, extent, scissor);
            pipeline.push(ctx, cmd, bytemuck::bytes_of(&Push { pixel_scale: if coarse { COARSE_SCALE } else { 1 } }));
            for range in per_pixel() {
                // SAFETY: inside the scope with the pipeline bound; 36 vertices make the box,
                // and the range lies within the instance list (`raymarch_scale::arrange`).
                unsafe { device.cmd_draw(cmd, 36, range.count, 0, range.first) };
            }
            // SAFETY: the scope begun above.
            unsafe { device.cmd_end_rendering(cmd) };
        })?;
        if direct {
            return Ok(());
        }
        for copy in coarse_copies {
            self.add_coarse_copy(frame, targets, uniforms, instance_buffer, pool, shadow, volume, copy, tile)?;
        }
        Ok(())
    }

    /// One copy marched coarse into the linked list, over its pixels within `tile` (none: it
    /// adds nothing): its rays into the coarse targets over the texels those pixels read, then
    /// linked at those pixels.
    #[allow(clippy::too_many_arguments)]
    fn add_coarse_copy(
        &self,
        frame: &mut FrameRecorder,
        targets: &Targets,
        uniforms: &Buffer,
        instance_buffer: &Buffer,
        pool: &PpllPool,
        shadow: &ShadowMap,
        volume: &VolumeResources,
        copy: &CoarseCopy,
        tile: vk::Rect2D,
    ) -> Result<()> {
        let Some(pixels) = overlap(tile, copy.pixels) else { return Ok(()) };
        let entry = copy.entry;
        let mut uses = march_reads(targets, uniforms, instance_buffer, shadow, volume);
        uses.push(image(&targets.coarse_raymarch, Use::ColorAttachment));
        uses.push(image(&targets.coarse_depth, Use::ColorAttachment));
        uses.extend(pool.uses(Use::StorageWrite(Stage::Fragment)));
        let texels = coarse_texels(targets, pixels);
        frame.pass("raymarch", &uses, |ctx, cmd| {
            let attachment = |view| {
                vk::RenderingAttachmentInfo::default()
                    .image_view(view)
                    .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                    .load_op(vk::AttachmentLoadOp::CLEAR)
                    .store_op(vk::AttachmentStoreOp::STORE)
                    .clear_value(vk::ClearValue { color: vk::ClearColorValue { float32: [0.0; 4] } })
            };
            let color = [attachment(targets.coarse_raymarch.view), attachment(targets.coarse_depth.view)];
            // Only the texels the link reads are cleared and marched.
            let rendering = vk::RenderingInfo::default().render_area(texels).layer_count(1).color_attachments(&color);
            let device = &ctx.device;
            // SAFETY: `cmd` is recording; both coarse targets are in the layout the pass declared.
            unsafe { device.cmd_begin_rendering(cmd, &rendering) };
            set_viewport_scissor(device, cmd, targets.coarse_extent(), texels);
            self.coarse.bind(ctx, cmd, &self.descriptors);
            self.coarse.push(ctx, cmd, bytemuck::bytes_of(&Push { pixel_scale: COARSE_SCALE }));
            // SAFETY: inside the scope with the pipeline bound; 36 vertices make the box of
            // the one entry, which lies within the instance list.
            unsafe {
                device.cmd_draw(cmd, 36, 1, 0, entry);
                device.cmd_end_rendering(cmd);
            }
        })?;
        let mut uses = vec![
            buffer(uniforms, Use::StorageRead(Stage::Compute)),
            image(&targets.coarse_raymarch, Use::StorageRead(Stage::Compute)),
            image(&targets.coarse_depth, Use::StorageRead(Stage::Compute)),
        ];
        uses.extend(pool.uses(Use::StorageWrite(Stage::Compute)));
        frame.pass("raymarch", &uses, |ctx, cmd| {
            self.link.bind(ctx, cmd, &self.descriptors);
            let (x, y) = (pixels.offset.x, pixels.offset.y);
            let rect = [x, y, x + pixels.extent.width as i32, y + pixels.extent.height as i32];
            self.link.push(ctx, cmd, bytemuck::bytes_of(&LinkPush { rect }));
            self.link.dispatch(ctx, cmd, [pixels.extent.width, pixels.extent.height, 1]);
        })
    }
}

/// What every march reads: frame uniforms and instances, the volume, the scene depth and
/// the shadow map.
fn march_reads<'a>(targets: &'a Targets, uniforms: &'a Buffer, instances: &'a Buffer, shadow: &'a ShadowMap, volume: &'a VolumeResources) -> Vec<(Resource<'a>, Use)> {
    let mut uses = vec![
        buffer(uniforms, Use::StorageRead(Stage::Vertex)),
        buffer(uniforms, Use::StorageRead(Stage::Fragment)),
        buffer(instances, Use::StorageRead(Stage::Vertex)),
        buffer(instances, Use::StorageRead(Stage::Fragment)),
        image(&volume.occupancy, Use::Sampled(Stage::Fragment)),
        image(&targets.depth, Use::Sampled(Stage::Fragment)),
        image(&shadow.map, Use::Sampled(Stage::Fragment)),
    ];
    uses.extend(volume.sampled_uses(Stage::Fragment));
    uses
}

/// The pixels two rects share, if any.
fn overlap(a: vk::Rect2D, b: vk::Rect2D) -> Option<vk::Rect2D> {
    let (x0, y0) = (a.offset.x.max(b.offset.x), a.offset.y.max(b.offset.y));
    let x1 = (a.offset.x + a.extent.width as i32).min(b.offset.x + b.extent.width as i32);
    let y1 = (a.offset.y + a.extent.height as i32).min(b.offset.y + b.extent.height as i32);
    (x1 > x0 && y1 > y0).then(|| vk::Rect2D { offset: vk::Offset2D { x: x0, y: y0 }, extent: vk::Extent2D { width: (x1 - x0) as u32, height: (y1 - y0) as u32 } })
}

/// The coarse texels that the bilinear upsampling of view pixels `pixels` reads: a pixel's
/// centre maps to texel coordinate (p + 0.5) · coarse / view − 0.5, between the texel below
/// and the one above, so one texel beyond each side covers it at any view size.
pub fn coarse_texels(targets: &Targets, pixels: vk::Rect2D) -> vk::Rect2D {
    let coarse = targets.coarse_extent();
    let along = |first: i32, count: u32, view: u32, side: u32| {
        let to_texel = |p: f32| (p * side as f32 / view as f32).floor() as i64;
        let lo = (to_texel(first as f32) - 1).clamp(0, side as i64) as u32;
        let hi = (to_texel((first + count as i32) as f32) + 2).clamp(0, side as i64) as u32;
        (lo, hi - lo)
    };
    let (x, width) = along(pixels.offset.x, pixels.extent.width, targets.width, coarse.width);
    let (y, height) = along(pixels.offset.y, pixels.extent.height, targets.height, coarse.height);
    vk::Rect2D { offset: vk::Offset2D { x: x as i32, y: y as i32 }, extent: vk::Extent2D { width, height } }
}

