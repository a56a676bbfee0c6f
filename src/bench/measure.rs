//! One scenario on the GPU: warm-up frames, then measured frames each submitted pass by pass
//! (so the per-pass timestamps are right on every driver), medians per pass; a last frame is
//! read back for the accuracy comparison. Memory by resource and hair pixels come with it.
//! Scenarios compared with each other can be measured in turn, frame by frame.

use super::median;
use crate::gpu::GpuContext;
use crate::render::camera::Camera;
use crate::render::{Renderer, SceneContent, Submission};
use crate::settings::RenderSettings;
use anyhow::Result;
use std::sync::Arc;

/// What the GPU did for one scenario.
#[derive(Clone, Debug)]
pub struct Measured {
    /// Median GPU ms per pass, in execution order.
    pub passes: Vec<(&'static str, f64)>,
    /// Median GPU ms of the whole frame.
    pub frame_ms: f64,
    pub hair_pixels: u64,
    /// GPU memory by resource (bytes).
    pub memory: Vec<(&'static str, u64)>,
    /// The last frame, RGBA8 sRGB.
    pub image: Vec<u8>,
    /// Strands drawn (summed over the styles and copies, after `strand_ratio` and the strand
    /// level of detail).
    pub strands: u64,
    /// Mean raymarch samples per ray (0 when the raymarcher did not run).
    pub samples_per_ray: f64,
    pub ppll_fragments: u64,
}

/// The camera `vkhr bench` puts at `distance` radii from the content.
pub fn camera(content: &SceneContent, settings: &RenderSettings, distance: f32, width: u32, height: u32) -> Camera {
    let (center, radius) = content.framing_sphere(settings);
    Camera::framing(center, radius, Some(distance), settings, width as f32 / height as f32)
}

#[allow(clippy::too_many_arguments)]
pub fn measure(
    ctx: &Arc<GpuContext>,
    content: &SceneContent,
    settings: &RenderSettings,
    camera: &Camera,
    width: u32,
    height: u32,
    warmup: usize,
    frames: usize,
) -> Result<Measured> {
    let mut measured = measure_interleaved(ctx, content, &[(settings, camera)], width, height, warmup, frames)?;
    Ok(measured.remove(0))
}

/// Several scenarios measured frame by frame in turn (each measured frame of one, then of the
/// next, starting one further each round), so that a machine whose speed drifts (a shared VM,
/// a GPU's clocks) slows each of them alike and their ratios hold. Every renderer is alive
/// at once.
#[allow(clippy::too_many_arguments)]
pub fn measure_interleaved(
    ctx: &Arc<GpuContext>,
    content: &SceneContent,
    scenarios: &[(&RenderSettings, &Camera)],
    width: u32,
    height: u32,
    warmup: usize,
    frames: usize,
) -> Result<Vec<Measured>> {
    let mut runs = Vec::with_capacity(scenarios.len());
    for &(settings, camera) in scenarios {
        runs.push(Run::new(ctx, content, settings, camera, width, height, warmup)?);
    }
    for round in 0..frames.max(1) {
        for k in 0..runs.len() {
            let i = (round + k) % runs.len();
            runs[i].frame()?;
        }
    }
    runs.into_iter().map(|r| r.finish(content)).collect()
}

/// One scenario's renderer and the frame times taken so far.
struct Run<'a> {
    renderer: Renderer,
    settings: &'a RenderSettings,
    camera: &'a Camera,
    per_pass: Vec<(&'static str, Vec<f64>)>,
    totals: Vec<f64>,
}

impl<'a> Run<'a> {
    fn new(ctx: &Arc<GpuContext>, content: &SceneContent, settings: &'a RenderSettings, camera: &'a Camera, width: u32, height: u32, warmup: usize) -> Result<Run<'a>> {
        let mut renderer = Renderer::for_scene(ctx.clone(), &content.refs(), &content.meshes, settings, camera, width, height)?;
        for _ in 0..warmup {
            renderer.render(settings, camera, Submission::PerPass, false)?;
        }
        Ok(Run { renderer, settings, camera, per_pass: Vec::new(), totals: Vec::new() })
    }

    /// A measured frame, submitted pass by pass.
    fn frame(&mut self) -> Result<()> {
        let out = self.renderer.render(self.settings, self.camera, Submission::PerPass, false)?;
        for (name, ms) in &out.passes {
            match self.per_pass.iter_mut().find(|(n, _)| n == name) {
                Some((_, v)) => v.push(*ms),
                None => self.per_pass.push((name, vec![*ms])),
            }
        }
        self.totals.push(out.frame_ms);
        Ok(())
    }

    /// The medians, and a last frame read back.
    fn finish(mut self, content: &SceneContent) -> Result<Measured> {
        let last = self.renderer.render(self.settings, self.camera, Submission::Single, true)?;
        // Strands drawn: each style's share after `strand_ratio` and the strand level of detail.
        let strands = content
            .styles
            .iter()
            .zip(&last.lod.strand_ratios)
            .map(|(s, &ratio)| (s.hair.strands as f64 * ratio as f64).round() as u64)
            .sum::<u64>()
            * self.settings.instances as u64;
        Ok(Measured {
            passes: self.per_pass.into_iter().map(|(n, mut v)| (n, median(&mut v))).collect(),
            frame_ms: median(&mut self.totals),
            hair_pixels: last.hair_pixels,
            memory: self.renderer.memory(),
            image: last.pixels.unwrap_or_default(),
            strands,
            samples_per_ray: last.volume.map_or(0.0, |v| v.samples_per_ray),
            ppll_fragments: last.ppll.map_or(0, |p| p.fragments),
        })
    }
}
