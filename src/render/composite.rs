//! Composite: the premultiplied hair colour (with a coarse raymarch upsampled over it, where
//! the frame marched one) over the meshes' layer (where they drew) or the background, encoded
//! to sRGB into the RGBA8 output, counting the pixels that hair covers (alpha > 0).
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

    /// `background` is linear RGB; `coarse`: the raymarch drew into the coarse target.
    pub fn add(&self, frame: &mut FrameRecorder, targets: &Targets, background: [f32; 3], meshes: bool, coarse: bool) -> Result<()> {
        let uses = [
            image(&targets.color, Use::StorageRead(Stage::Compute)),
            image(&targets.mesh_color, Use::StorageRead(Stage::Compute)),
            image(&targets.coarse_raymarch, Use::StorageRead(Stage::Compute)),
            image(&targets.output, Use::StorageWrite(Stage::Compute)),
            buffer(&targets.counters, Use::StorageWrite(Stage::Compute)),
        ];
        let push = Push {
            background: [background[0], background[1], background[2], 1.0],
            size: [targets.width, targets.height],
            meshes: meshes as u32,
            coarse: coarse as u32,
        };
        frame.pass("composite", &uses, |ctx, cmd| {
            self.pipeline.bind(ctx, cmd, &self.descriptors);
            self.pipeline.push(ctx, cmd, bytemuck::bytes_of(&push));
            self.pipeline.dispatch(ctx, cmd, [targets.width, targets.height, 1]);
        })
    }
}
