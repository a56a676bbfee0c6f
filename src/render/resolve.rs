//! Resolve the per-pixel linked list: sort and blend every pixel's fragments into the colour
//! target (k nearest sorted, the rest merged order-independently).
//!
//! Reads: frame uniforms, PPLL heads, nodes, counter. Writes: colour target, frame counters
//! (the linked list's figures, for the host). Over the part of the screen tile (the whole view
//! unless the list is rendered in tiles) that the hair can reach (`screen_rect.rs`): every
//! other head is empty. Its pipeline is specialized for the k-buffer's size and rebuilt when
//! `k_buffer` changes.

use super::graph::{buffer, image, FrameRecorder, Stage, Use};
use super::ppll::PpllPool;
use super::targets::Targets;
use crate::gpu::pipeline;
use crate::gpu::{Buffer, DescriptorSet, GpuContext, Pipeline, PipelineLayout, Shader};
use crate::shader_interface::{binding, spec_constant};
use std::sync::Arc;
use anyhow::Result;
use ash::vk;

pub struct ResolvePass {
    pipeline: Pipeline,
    /// The k-buffer size `pipeline` was specialized for.
    k: u32,
    shader: Shader,
    layout: Arc<PipelineLayout>,
    descriptors: DescriptorSet,
}

fn specialized(ctx: &GpuContext, shader: &Shader, layout: &Arc<PipelineLayout>, k: u32) -> Result<Pipeline> {
    pipeline::compute_specialized(ctx, shader, layout, &[(spec_constant::K_BUFFER, k)])
}

impl ResolvePass {
    pub fn new(ctx: &GpuContext, targets: &Targets, uniforms: &Buffer, pool: &PpllPool, k: u32) -> Result<ResolvePass> {
        let shader = Shader::load("ppll/resolve.comp")?;
        let descriptors = DescriptorSet::for_shaders(ctx, &[&shader])?;
        descriptors.bind_buffer(binding::FRAME, uniforms)?;
        descriptors.bind_storage_image(binding::HAIR_COLOR_TARGET, &targets.color)?;
        descriptors.bind_buffer(binding::COUNTERS, &targets.counters)?;
        pool.bind(&descriptors)?;
        descriptors.check_complete("ppll_resolve")?;
        let layout = PipelineLayout::new(ctx, &descriptors, 8, vk::ShaderStageFlags::COMPUTE)?;
        let pipeline = specialized(ctx, &shader, &layout, k)?;
        Ok(ResolvePass { pipeline, k, shader, layout, descriptors })
    }

    /// Resolve with a k-buffer of `k` fragments from the next frame on (a new pipeline when
    /// it changed; the settings bound k to 1..=MAX_K_BUFFER).
    pub fn use_k(&mut self, ctx: &GpuContext, k: u32) -> Result<()> {
        if k != self.k {
            self.pipeline = specialized(ctx, &self.shader, &self.layout, k)?;
            self.k = k;
        }
        Ok(())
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
