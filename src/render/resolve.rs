//! Resolve the per-pixel linked list: sort and blend every pixel's fragments into the colour
//! target (k nearest sorted, the rest merged order-independently).
//!
//! Reads: frame uniforms, PPLL heads, nodes, counter. Writes: colour target, frame counters
//! (the linked list's figures, for the host). Over the part of the screen tile (the whole view
//! unless the list is rendered in tiles) that the hair can reach (`screen_rect.rs`): every
//! other head is empty.

use super::graph::{buffer, image, FrameRecorder, Stage, Use};
use super::ppll::PpllPool;
use super::targets::Targets;
use crate::gpu::pipeline;
use crate::gpu::{Buffer, DescriptorSet, GpuContext, Pipeline, PipelineLayout, Shader};
use crate::shader_interface::binding;
use anyhow::Result;
use ash::vk;

pub struct ResolvePass {
    pipeline: Pipeline,
    descriptors: DescriptorSet,
}

impl ResolvePass {
    pub fn new(ctx: &GpuContext, targets: &Targets, uniforms: &Buffer, pool: &PpllPool) -> Result<ResolvePass> {
        let shader = Shader::load("ppll/resolve.comp")?;
        let descriptors = DescriptorSet::for_shaders(ctx, &[&shader])?;
        descriptors.bind_buffer(binding::FRAME, uniforms)?;
        descriptors.bind_storage_image(binding::HAIR_COLOR_TARGET, &targets.color)?;
        descriptors.bind_buffer(binding::COUNTERS, &targets.counters)?;
        pool.bind(&descriptors)?;
        descriptors.check_complete("ppll_resolve")?;
        let layout = PipelineLayout::new(ctx, &descriptors, 8, vk::ShaderStageFlags::COMPUTE)?;
        let pipeline = pipeline::compute(ctx, &shader, &layout)?;
        Ok(ResolvePass { pipeline, descriptors })
    }

    /// Rebind the pool after it was reallocated.
    pub fn bind_pool(&self, pool: &PpllPool) -> Result<()> {
        pool.bind(&self.descriptors)
    }

    pub fn add(&self, frame: &mut FrameRecorder, targets: &Targets, uniforms: &Buffer, pool: &PpllPool, tile: vk::Rect2D) -> Result<()> {
        let mut uses = vec![
            buffer(uniforms, Use::StorageRead(Stage::Compute)),
            image(&targets.color, Use::StorageWrite(Stage::Compute)),
            buffer(&targets.counters, Use::StorageWrite(Stage::Compute)),
        ];
        uses.extend(pool.uses(Use::StorageRead(Stage::Compute)));
        frame.pass("ppll_resolve", &uses, |ctx, cmd| {
            self.pipeline.bind(ctx, cmd, &self.descriptors);
            let origin = [tile.offset.x as u32, tile.offset.y as u32];
            self.pipeline.push(ctx, cmd, bytemuck::cast_slice(&origin));
            self.pipeline.dispatch(ctx, cmd, [tile.extent.width, tile.extent.height, 1]);
        })
    }
}
