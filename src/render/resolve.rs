//! Resolve the per-pixel linked list: sort and blend every pixel's fragments into the colour
//! target (k nearest sorted, the rest merged order-independently).
//!
//! Reads: frame uniforms, PPLL heads, nodes, counter. Writes: colour target, frame counters
//! (the linked list's figures, for the host). Over the part of the screen tile (the whole view
//! unless the list is rendered in tiles) that the hair can reach (`screen_rect.rs`): every
//! other head is empty. Its pipeline is specialized for the k-buffer's size (one per size
//! used, kept).
//!
//! With the strand level of detail the k-buffer holds fewer (`k_for`): where it draws a share
//! r of the strands a pixel's list holds r of its layers, and k r of them are the same share
//! of it as k of the whole list; each kept strand stands for 1 / r strands (at the hair's mean
//! density it stops as much light), so what lies behind them, merged order-independently,
//! shows no more than behind k whole layers. The k-buffer's insertions are most of the
//! resolve's work where a pixel holds two or three times k fragments.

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
    /// The pipeline of each k-buffer size used so far (compiled on first use), and the one in use.
    pipelines: Vec<(u32, Pipeline)>,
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
        Ok(ResolvePass { pipelines: vec![(k, pipeline)], k, shader, layout, descriptors })
    }

    /// Resolve with a k-buffer of `k` fragments from the next frame on (its pipeline compiled
    /// the first time; the settings bound k to 1..=MAX_K_BUFFER).
    pub fn use_k(&mut self, ctx: &GpuContext, k: u32) -> Result<()> {
        if !self.pipelines.iter().any(|(size, _)| *size == k) {
            let pipeline = specialized(ctx, &self.shader, &self.layout, k)?;
            self.pipelines.push((k, pipeline));
        }
        self.k = k;
        Ok(())
    }

    /// The k-buffer size in use.
    pub fn k(&self) -> u32 {
        self.k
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
        let pipeline = self.pipelines.iter().find(|(size, _)| *size == self.k).map(|(_, p)| p).expect("use_k compiled the pipeline of the size in use");
        frame.pass("ppll_resolve", &uses, |ctx, cmd| {
            pipeline.bind(ctx, cmd, &self.descriptors);
            let origin = [tile.offset.x as u32, tile.offset.y as u32];
            pipeline.push(ctx, cmd, bytemuck::cast_slice(&origin));
            pipeline.dispatch(ctx, cmd, [tile.extent.width, tile.extent.height, 1]);
        })
    }
}

/// The fewest fragments the k-buffer sorts under the strand level of detail: below four a
/// pixel's partly covered band fragments (most of an anti-aliased strand's) leave too much
/// to the merged rest, and four still cost the default view (19% of its strands drawn) 0.0007
/// of FLIP inside the hair against eight, for about 12 ms of its ~250 ms frame on lavapipe
/// (README "Measured: strand level of detail", the k-buffer).
pub const MIN_LOD_K: u32 = 8;

/// The k-buffer size for a linked list of strands whose level of detail draws at most share
/// `kept` of a style's strands (the nearest copy's; None: the list holds other fragments too,
/// a raymarched copy's): `k_buffer` × `kept`, rounded up to a power of two (a few pipelines,
/// each compiled once) and at least `MIN_LOD_K`, never more than `k_buffer`.
pub fn k_for(k_buffer: u32, kept: Option<f32>) -> u32 {
    let Some(kept) = kept.filter(|r| r.is_finite() && *r < 1.0) else { return k_buffer };
    let wanted = ((k_buffer as f32 * kept.max(0.0)).ceil() as u32).next_power_of_two();
    wanted.max(MIN_LOD_K).min(k_buffer)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_k_buffer_holds_the_kept_strands_that_stop_what_k_whole_layers_would() {
        // Every strand, or other fragments in the list: k_buffer as set.
        assert_eq!(k_for(16, None), 16);
        assert_eq!(k_for(16, Some(1.0)), 16);
        assert_eq!(k_for(16, Some(f32::NAN)), 16);
        // k r kept layers, up to a power of two and at least MIN_LOD_K (8): the default view
        // (drawing 0.19 of its strands) sorts 8, the ponytail at 8 radii (0.48) 8, the bear
        // at 8 radii (0.64) 16.
        assert_eq!(k_for(16, Some(0.188)), 8);
        assert_eq!(k_for(32, Some(0.188)), 8);
        assert_eq!(k_for(64, Some(0.188)), 16);
        assert_eq!(k_for(16, Some(0.484)), 8);
        assert_eq!(k_for(16, Some(0.5)), 8);
        assert_eq!(k_for(16, Some(0.51)), 16);
        assert_eq!(k_for(16, Some(0.636)), 16);
        assert_eq!(k_for(64, Some(0.3)), 32);
        // Never below eight, never above what was asked for.
        assert_eq!(k_for(16, Some(1.0 / 64.0)), MIN_LOD_K);
        assert_eq!(k_for(2, Some(0.1)), 2);
        assert_eq!(k_for(5, Some(0.9)), 5);
        // Each kept layer of share r stops what 1 / r whole layers of alpha 0.5 do.
        for r in [0.1f32, 0.25, 0.4, 0.5] {
            let k = k_for(16, Some(r));
            let kept_alpha = 1.0 - 0.5f32.powf(1.0 / r);
            assert!((1.0 - kept_alpha).powi(k as i32) <= 0.5f32.powi(16) * 1.0001, "r {r}: {k} kept layers let more through");
        }
    }
}
