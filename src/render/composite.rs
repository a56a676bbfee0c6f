//! Composite: the premultiplied hair colour over the meshes' layer (where they drew) or the
//! background, encoded to sRGB into the RGBA8 output, counting the pixels that hair covers
//! (alpha > 0).
//!
//! Reads: hair colour target, mesh colour layer. Writes: output image, hair-pixel counter.

use super::graph::{buffer, image, FrameRecorder, Stage, Use};
use super::targets::Targets;
use crate::gpu::pipeline;
use crate::gpu::{binding, DescriptorSet, GpuContext, Pipeline};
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
    _pad: u32,
}

pub struct CompositePass {
    pipeline: Pipeline,
    descriptors: DescriptorSet,
}

impl CompositePass {
    pub fn new(ctx: &GpuContext, targets: &Targets) -> Result<CompositePass> {
        use vk::DescriptorType as D;
        let stage = vk::ShaderStageFlags::COMPUTE;
        let descriptors = DescriptorSet::new(
            ctx,
            &[
                binding(0, D::STORAGE_IMAGE, stage),
                binding(1, D::STORAGE_IMAGE, stage),
                binding(2, D::STORAGE_BUFFER, stage),
                binding(3, D::STORAGE_IMAGE, stage),
            ],
        )?;
        descriptors.write_image(ctx, 3, D::STORAGE_IMAGE, targets.mesh_color.view, vk::ImageLayout::GENERAL, vk::Sampler::null());
        descriptors.write_image(ctx, 0, D::STORAGE_IMAGE, targets.color.view, vk::ImageLayout::GENERAL, vk::Sampler::null());
        descriptors.write_image(ctx, 1, D::STORAGE_IMAGE, targets.output.view, vk::ImageLayout::GENERAL, vk::Sampler::null());
        descriptors.write_buffer(ctx, 2, D::STORAGE_BUFFER, &targets.counters);
        let layout = pipeline::layout(ctx, &[descriptors.layout], std::mem::size_of::<Push>() as u32, stage)?;
        let pipeline = pipeline::compute(ctx, "composite/composite.comp", layout)?;
        Ok(CompositePass { pipeline, descriptors })
    }

    /// `background` is linear RGB.
    pub fn add(&self, frame: &mut FrameRecorder, targets: &Targets, background: [f32; 3], meshes: bool) -> Result<()> {
        let uses = [
            image(&targets.color, Use::StorageRead(Stage::Compute)),
            image(&targets.mesh_color, Use::StorageRead(Stage::Compute)),
            image(&targets.output, Use::StorageWrite(Stage::Compute)),
            buffer(&targets.counters, Use::StorageWrite(Stage::Compute)),
        ];
        let push = Push {
            background: [background[0], background[1], background[2], 1.0],
            size: [targets.width, targets.height],
            meshes: meshes as u32,
            _pad: 0,
        };
        frame.pass("composite", &uses, |ctx, cmd| unsafe {
            let device = &ctx.device;
            device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline.raw);
            device.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline.layout, 0, &[self.descriptors.set], &[]);
            device.cmd_push_constants(cmd, self.pipeline.layout, vk::ShaderStageFlags::COMPUTE, 0, bytemuck::bytes_of(&push));
            device.cmd_dispatch(cmd, targets.width.div_ceil(8), targets.height.div_ceil(8), 1);
        })
    }

    pub fn destroy(&mut self, ctx: &GpuContext) {
        self.pipeline.destroy(ctx);
        self.descriptors.destroy(ctx);
    }
}
