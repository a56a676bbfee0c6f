//! transmittance: the light's transmittance through the strands and their ambient occlusion,
//! once per 2³- or 4³-voxel cell (`lighting_cell`; volume_lighting in the shaders' words).
//!
//! Reads: frame uniforms, density, moments, occupancy (cells far from hair are not marched).
//! Writes: transmittance, AO.

use super::{VolumeResources, VolumeSamplers};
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
    pub fn new(ctx: &GpuContext, uniforms: &Buffer, volume: &VolumeResources, samplers: &VolumeSamplers) -> Result<TransmittancePass> {
        let shader = Shader::load("volume/transmittance.comp")?;
        let descriptors = DescriptorSet::for_shaders(ctx, &[&shader])?;
        descriptors.bind_buffer(binding::FRAME, uniforms)?;
        let layout = PipelineLayout::new(ctx, &descriptors, 0, vk::ShaderStageFlags::empty())?;
        let pipeline = pipeline::compute(ctx, &shader, &layout)?;
        let pass = TransmittancePass { pipeline, descriptors };
        pass.bind_volume(ctx, volume, samplers)?;
        pass.descriptors.check_complete("transmittance")?;
        Ok(pass)
    }

    pub fn bind_volume(&self, ctx: &GpuContext, volume: &VolumeResources, samplers: &VolumeSamplers) -> Result<()> {
        // What it writes is not what it samples (the shader reads density, moments, occupancy).
        volume.bind_sampled(&self.descriptors, samplers)?;
        self.descriptors.bind_sampled(binding::OCCUPANCY, &volume.occupancy, ctx.nearest_sampler())?;
        self.descriptors.bind_storage_image(binding::TRANSMITTANCE_OUT, &volume.transmittance)?;
        self.descriptors.bind_storage_image(binding::AO_OUT, &volume.ao)
    }

    pub fn add(&self, frame: &mut FrameRecorder, uniforms: &Buffer, volume: &VolumeResources) -> Result<()> {
        let uses = [
            buffer(uniforms, Use::StorageRead(Stage::Compute)),
            image(&volume.density, Use::Sampled(Stage::Compute)),
            image(&volume.moments_a, Use::Sampled(Stage::Compute)),
            image(&volume.moments_b, Use::Sampled(Stage::Compute)),
            image(&volume.occupancy, Use::Sampled(Stage::Compute)),
            image(&volume.transmittance, Use::StorageWrite(Stage::Compute)),
            image(&volume.ao, Use::StorageWrite(Stage::Compute)),
        ];
        let e = volume.transmittance.extent;
        frame.pass("transmittance", &uses, |ctx, cmd| {
            self.pipeline.bind(ctx, cmd, &self.descriptors);
            self.pipeline.dispatch(ctx, cmd, [e.width, e.height, e.depth]);
        })
    }
}
