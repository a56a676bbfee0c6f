//! The viewer's reference renderer: the CPU path tracer accumulating samples progressively
//! (one pass over the image per frame, up to `reference_samples`), restarting whenever the
//! settings, the camera or the view change, shown through `Renderer::show_pixels`.

use crate::reference::{gpu_ao_radius, Accumulator, Progress, ReferenceOptions, ReferenceScene};
use crate::render::camera::Camera;
use crate::render::{FrameOutput, Renderer, SceneContent};
use crate::settings::RenderSettings;
use anyhow::Result;
use std::time::Instant;

/// The scene traced, the samples so far, and what they were taken with.
pub struct ReferenceView {
    scene: ReferenceScene,
    accumulator: Accumulator,
    settings: RenderSettings,
    camera: Camera,
}

impl ReferenceView {
    /// Samples per pixel so far.
    pub fn samples(&self) -> u32 {
        self.accumulator.samples()
    }
}

/// One viewer frame of the reference renderer: restart if anything changed, take one more
/// sample per pixel unless converged, show the mean. The output carries the sample count as
/// its only "pass" (`reference`, in CPU ms).
pub fn frame(view: &mut Option<ReferenceView>, content: &SceneContent, settings: &RenderSettings, camera: &Camera, renderer: &mut Renderer, readback: bool) -> Result<FrameOutput> {
    let start = Instant::now();
    let size = (renderer.width, renderer.height);
    let stale = view.as_ref().is_none_or(|v| v.settings != *settings || v.camera != *camera || (v.scene.width, v.scene.height) != size);
    if stale {
        // The old scene first: two BVHs of a large style may not fit.
        *view = None;
        let scene = ReferenceScene::new(content, settings, camera, size.0, size.1)?;
        let accumulator = Accumulator::new(&scene);
        *view = Some(ReferenceView { scene, accumulator, settings: settings.clone(), camera: *camera });
    }
    let v = view.as_mut().expect("made above");
    if v.accumulator.samples() < settings.reference_samples {
        let options = ReferenceOptions { progress: Progress::Hidden, ..ReferenceOptions::new(settings, gpu_ao_radius(content, settings)) };
        v.accumulator.add(&v.scene, settings, &options, 1)?;
        log::info!("reference: {} samples per pixel", v.accumulator.samples());
    }
    let pixels = v.accumulator.srgb();
    renderer.show_pixels(&pixels)?;
    let ms = start.elapsed().as_secs_f64() * 1e3;
    Ok(FrameOutput {
        passes: vec![("reference", ms)],
        frame_ms: ms,
        hair_pixels: 0,
        ppll: None,
        volume: None,
        lod: Default::default(),
        pixels: readback.then_some(pixels),
    })
}
