//! transmittance: (1 - alpha)^strands towards the light, once per 2³- or 4³-voxel cell.
//!
//! Reads: frame uniforms, density. Writes: transmittance.

use super::VolumeResources;
use crate::gpu::pipeline;
use crate::gpu::{Buffer, DescriptorSet, GpuContext, Pipeline, PipelineLayout, Shader};
use crate::render::graph::{buffer, image, FrameRecorder, Stage, Use};
use crate::shader_interface::binding;
use anyhow::Result;
use ash::vk;

pub struct TransmittancePass {
    pipeline: Pipeline,
    descriptors: DescriptorSet,
}

impl TransmittancePass {
    pub fn new(ctx: &GpuContext, uniforms: &Buffer, volume: &VolumeResources, sampler: vk::Sampler) -> Result<TransmittancePass> {
        let shader = Shader::load("volume/transmittance.comp")?;
        let descriptors = DescriptorSet::for_shaders(ctx, &[&shader])?;
        descriptors.bind_buffer(binding::FRAME, uniforms)?;
        let layout = PipelineLayout::new(ctx, &descriptors, 0, vk::ShaderStageFlags::empty())?;
        let pipeline = pipeline::compute(ctx, &shader, &layout)?;
        let pass = TransmittancePass { pipeline, descriptors };
        pass.bind_volume(volume, sampler)?;
        pass.descriptors.check_complete("transmittance")?;
        Ok(pass)
    }

    pub fn bind_volume(&self, volume: &VolumeResources, sampler: vk::Sampler) -> Result<()> {
        self.descriptors.bind_sampled(binding::DENSITY, &volume.density, sampler)?;
        self.descriptors.bind_storage_image(binding::TRANSMITTANCE_OUT, &volume.transmittance)
    }

    pub fn add(&self, frame: &mut FrameRecorder, uniforms: &Buffer, volume: &VolumeResources) -> Result<()> {
        let uses = [
            buffer(uniforms, Use::StorageRead(Stage::Compute)),
            image(&volume.density, Use::Sampled(Stage::Compute)),
            image(&volume.transmittance, Use::StorageWrite(Stage::Compute)),
        ];
        let e = volume.transmittance.extent;
        frame.pass("transmittance", &uses, |ctx, cmd| {
            self.pipeline.bind(ctx, cmd, &self.descriptors);
            self.pipeline.dispatch(ctx, cmd, [e.width, e.height, e.depth]);
        })
    }
}
