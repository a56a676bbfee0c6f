//! Composite: the premultiplied hair colour (with a coarse raymarch upsampled over it, where
//! the frame marched one) over the meshes' layer (where they drew) or the background, encoded
//! to sRGB into the RGBA8 output, counting the pixels that hair covers (alpha > 0). Without
//! meshes, only the part of the view the hair can reach (`screen_rect.rs`) is composited and
//! the rest cleared to the background: the far ponytail's 160x200 pixels had paid for a pass
//! over all 1280x720 (28 ms of a 200 ms frame on lavapipe).
//!
//! Reads: hair colour target, coarse raymarch, mesh colour layer. Writes: output image,
//! hair-pixel counter.

use super::graph::{buffer, image, FrameRecorder, Stage, Use};
use super::targets::Targets;
use crate::gpu::pipeline;
use crate::gpu::{DescriptorSet, GpuContext, Pipeline, PipelineLayout, Shader};
use crate::shader_interface::binding;
use anyhow::Result;
use ash::vk;
use bytemuck::{Pod, Zeroable};

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Push {
    background: [f32; 4],
    size: [u32; 2],
    /// The first pixel composited (the dispatch covers the rect from there).
    origin: [u32; 2],
    /// 1 when the scene has meshes (the layer is then the view's size).
    meshes: u32,
    /// 1 when the raymarch drew into the coarse target.
    coarse: u32,
}

pub struct CompositePass {
    pipeline: Pipeline,
    descriptors: DescriptorSet,
}

impl CompositePass {
    pub fn new(ctx: &GpuContext, targets: &Targets) -> Result<CompositePass> {
        let shader = Shader::load("composite/composite.comp")?;
        let descriptors = DescriptorSet::for_shaders(ctx, &[&shader])?;
        descriptors.bind_storage_image(binding::HAIR_COLOR_TARGET, &targets.color)?;
        descriptors.bind_storage_image(binding::MESH_COLOR, &targets.mesh_color)?;
        descriptors.bind_storage_image(binding::COARSE_RAYMARCH, &targets.coarse_raymarch)?;
        descriptors.bind_storage_image(binding::OUTPUT_IMAGE, &targets.output)?;
        descriptors.bind_buffer(binding::COUNTERS, &targets.counters)?;
        descriptors.check_complete("composite")?;
        let layout = PipelineLayout::new(ctx, &descriptors, std::mem::size_of::<Push>() as u32, vk::ShaderStageFlags::COMPUTE)?;
        let pipeline = pipeline::compute(ctx, &shader, &layout)?;
        Ok(CompositePass { pipeline, descriptors })
    }

    /// `background` is linear RGB; `coarse`: the raymarch drew into the coarse target
    /// (`pixel_scale` view pixels per texel); `hair`: where the hair can be (None: anywhere).
    #[allow(clippy::too_many_arguments)]
    pub fn add(&self, frame: &mut FrameRecorder, targets: &Targets, background: [f32; 3], meshes: bool, coarse: bool, pixel_scale: u32, hair: Option<vk::Rect2D>) -> Result<()> {
        let full = vk::Rect2D { offset: vk::Offset2D { x: 0, y: 0 }, extent: vk::Extent2D { width: targets.width, height: targets.height } };
        // Meshes show anywhere; the coarse raymarch's bilinear upsampling reaches up to two
        // texels past the boxes' projection.
        let rect = match hair {
            Some(r) if !meshes => super::screen_rect::grow(r, if coarse { 2 * pixel_scale + 1 } else { 0 }, targets.width, targets.height),
            _ => full,
        };
        let push = Push {
            background: [background[0], background[1], background[2], 1.0],
            size: [targets.width, targets.height],
            origin: [rect.offset.x as u32, rect.offset.y as u32],
            meshes: meshes as u32,
            coarse: coarse as u32,
        };
        frame.begin_pass("composite")?;
        if rect != full {
            let srgb = background.map(crate::shading::linear_to_srgb);
            frame.step(&[image(&targets.output, Use::TransferDst)], |ctx, cmd| {
                let value = vk::ClearColorValue { float32: [srgb[0], srgb[1], srgb[2], 1.0] };
                let range = crate::gpu::memory::full_range(vk::ImageAspectFlags::COLOR);
                // SAFETY: `cmd` is recording; the output is in TRANSFER_DST (declared above).
                unsafe { ctx.device.cmd_clear_color_image(cmd, targets.output.raw, vk::ImageLayout::TRANSFER_DST_OPTIMAL, &value, &[range]) };
            })?;
        }
        let uses = [
            image(&targets.color, Use::StorageRead(Stage::Compute)),
            image(&targets.mesh_color, Use::StorageRead(Stage::Compute)),
            image(&targets.coarse_raymarch, Use::StorageRead(Stage::Compute)),
            image(&targets.output, Use::StorageWrite(Stage::Compute)),
            buffer(&targets.counters, Use::StorageWrite(Stage::Compute)),
        ];
        frame.step(&uses, |ctx, cmd| {
            self.pipeline.bind(ctx, cmd, &self.descriptors);
            self.pipeline.push(ctx, cmd, bytemuck::bytes_of(&push));
            self.pipeline.dispatch(ctx, cmd, [rect.extent.width.max(1), rect.extent.height.max(1), 1]);
        })?;
        frame.end_pass()
    }
}

