//! `--renderer reference` without a window: trace `reference_samples` samples per pixel on
//! every core, write the screenshot and (with `--stats`) the tracer's figures.

use super::{gpu_ao_radius, render, ReferenceOptions, ReferenceScene};
use crate::render::camera::Camera;
use crate::render::SceneContent;
use crate::settings::RenderSettings;
use anyhow::{Context as _, Result};
use serde::Serialize;
use std::path::Path;

/// What `--stats` holds for a reference render.
#[derive(Clone, Debug, Serialize)]
pub struct ReferenceStats {
    pub device: String,
    pub input: String,
    pub renderer: String,
    pub width: u32,
    pub height: u32,
    pub strands: usize,
    pub segments: usize,
    pub samples: u32,
    pub rays: u64,
    pub seconds: f64,
    pub rays_per_second: f64,
    pub threads: usize,
    /// Mean FLIP between the two independent half images (the noise).
    pub noise_flip: f32,
    pub hair_pixels: u64,
    /// World length of the AO rays.
    pub ao_radius: f32,
}

/// Where a headless reference render goes.
pub struct HeadlessTarget<'a> {
    pub input: &'a str,
    pub screenshot: Option<&'a Path>,
    pub stats: Option<&'a Path>,
}

/// Renders `content` as the GPU would see it from `camera` and reports one line on stdout.
pub fn run(content: &SceneContent, settings: &RenderSettings, camera: &Camera, width: u32, height: u32, target: &HeadlessTarget) -> Result<ReferenceStats> {
    let scene = ReferenceScene::new(content, settings, camera, width, height)?;
    let ao_radius = gpu_ao_radius(content, settings);
    let image = render(&scene, settings, &ReferenceOptions::new(settings, ao_radius))?;
    if let Some(path) = target.screenshot {
        crate::image_io::write_png(path, width, height, &image.srgb)?;
    }
    let stats = ReferenceStats {
        device: "cpu".into(),
        input: target.input.to_string(),
        renderer: "reference".into(),
        width,
        height,
        strands: content.strands(),
        segments: content.segments(),
        samples: image.samples,
        rays: image.rays,
        seconds: image.seconds,
        rays_per_second: image.rays as f64 / image.seconds.max(1e-9),
        threads: rayon::current_num_threads(),
        noise_flip: image.noise_flip,
        hair_pixels: image.hair_mask.iter().filter(|&&m| m).count() as u64,
        ao_radius,
    };
    if let Some(path) = target.stats {
        let text = serde_json::to_string_pretty(&stats)?;
        std::fs::write(path, text + "\n").with_context(|| format!("{}: cannot write the stats", path.display()))?;
    }
    println!(
        "vkhr: {} ({} strands, {} segments) at {width}x{height} on the CPU reference: {} samples per pixel in {:.1} s ({:.2} Mrays/s on {} threads), noise FLIP {:.4}, {:.1}% hair pixels{}",
        target.input,
        stats.strands,
        stats.segments,
        stats.samples,
        stats.seconds,
        stats.rays_per_second / 1e6,
        stats.threads,
        stats.noise_flip,
        100.0 * stats.hair_pixels as f64 / (width as f64 * height as f64),
        target.screenshot.map(|p| format!(" -> {}", p.display())).unwrap_or_default()
    );
    Ok(stats)
}
