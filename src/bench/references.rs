//! Reference images for `vkhr bench`, rendered by the path tracer (`crate::reference`) once
//! and cached on disk, keyed by everything they depend on: the hair (a hash of the prepared
//! strands), the camera, the size, the settings that shape the scene, the samples and the
//! renderer's version. The image is a PNG whose alpha is the hair mask (255 where a sample
//! stopped on a strand); its figures are beside it in JSON.
//!
//! The reference is the ground truth of the scene with every effect exact: whatever a
//! scenario approximates (k-buffer, volume, shadow model, AO model, strand subset, level of
//! detail) is compared with the same reference. What defines the scene (the hair, widths,
//! colours, light, camera) is kept.

use crate::reference::{self, Progress, ReferenceOptions, ReferenceScene};
use crate::render::camera::Camera;
use crate::render::SceneContent;
use crate::settings::RenderSettings;
use anyhow::{Context as _, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Bumped whenever the reference renderer's output changes for the same inputs.
pub const CACHE_VERSION: u32 = 1;

/// A reference image as the benchmark uses it.
#[derive(Clone, Debug)]
pub struct Reference {
    /// RGBA8 sRGB, alpha 255.
    pub srgb: Vec<u8>,
    pub hair_mask: Vec<bool>,
    pub figures: Figures,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Figures {
    pub samples: u32,
    /// Mean FLIP between the two independent half images.
    pub noise_flip: f32,
    pub rays: u64,
    pub seconds: f64,
    /// The key's text, for a person reading the cache.
    pub key: String,
}

/// The settings the reference renders a scenario's scene with: every effect on, every
/// approximation off (all strands, no level of detail).
pub fn truth_settings(settings: &RenderSettings) -> Result<RenderSettings> {
    let mut truth = settings.clone();
    let default = RenderSettings::default();
    truth.edit(|d| {
        d.renderer = crate::settings::RendererKind::Raster;
        // Shadows on (the reference traces them exactly whatever the GPU's technique).
        d.shadows = crate::settings::ShadowMode::Adsm;
        d.ambient_occlusion = true;
        d.strand_ratio = 1.0;
        d.animate = false;
        d.antialiasing = true;
        // Knobs of the GPU's approximations, which the reference does not read: at their
        // defaults, so that every scenario of one scene and camera shares one reference.
        d.k_buffer = default.k_buffer;
        d.ppll_nodes = default.ppll_nodes;
        d.volume_resolution = default.volume_resolution;
        d.raymarch_steps = default.raymarch_steps;
        d.voxelization = default.voxelization;
        d.volume_shading = default.volume_shading;
        d.empty_space_skipping = default.empty_space_skipping;
        d.transmittance_cache = default.transmittance_cache;
        d.early_termination = default.early_termination;
        d.shadow_map_size = default.shadow_map_size;
        d.shadow_density = default.shadow_density;
        d.strand_lod = default.strand_lod;
        d.lod_layers = default.lod_layers;
        d.shadow_kernel = default.shadow_kernel;
        d.shadow_stride = default.shadow_stride;
        d.lod_near = default.lod_near;
        d.lod_far = default.lod_far;
        d.lod_mode = default.lod_mode;
        d.lod_dither = default.lod_dither;
        d.animation_amplitude = default.animation_amplitude;
    })?;
    Ok(truth)
}

/// FNV-1a, 64 bits: a stable hash for cache keys (the same on every run and machine).
fn fnv(bytes: &[u8], mut hash: u64) -> u64 {
    for &b in bytes {
        hash ^= b as u64;
        hash = hash.wrapping_mul(0x100_0000_01b3);
    }
    hash
}

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// The cache key of a reference: (file stem, readable text).
pub fn key(content: &SceneContent, truth: &RenderSettings, camera: &Camera, width: u32, height: u32, samples: u32) -> (String, String) {
    let mut hair = FNV_OFFSET;
    for style in &content.styles {
        hair = fnv(bytemuck::cast_slice(&style.hair.positions), hair);
        hair = fnv(bytemuck::cast_slice(&style.hair.colors), hair);
        hair = fnv(bytemuck::cast_slice(&style.hair.indices), hair);
        hair = fnv(format!("{:?} {:?}", style.width, style.hints).as_bytes(), hair);
    }
    for mesh in &content.meshes {
        hair = fnv(bytemuck::cast_slice(&mesh.positions), hair);
        hair = fnv(bytemuck::cast_slice(&mesh.indices), hair);
    }
    let settings: Vec<String> = RenderSettings::names().into_iter().map(|n| format!("{n}={}", truth.get(n).unwrap_or_default())).collect();
    let text = format!(
        "v{CACHE_VERSION} hair {hair:016x} eye {:?} target {:?} fov {} {width}x{height} spp {samples} {}",
        camera.eye,
        camera.target,
        camera.fov_y,
        settings.join(" ")
    );
    (format!("{:016x}", fnv(text.as_bytes(), FNV_OFFSET)), text)
}

fn paths(dir: &Path, stem: &str) -> (PathBuf, PathBuf) {
    (dir.join(format!("{stem}.png")), dir.join(format!("{stem}.json")))
}

fn load(dir: &Path, stem: &str, text: &str, width: u32, height: u32) -> Option<Reference> {
    let (png, json) = paths(dir, stem);
    let figures: Figures = serde_json::from_str(&std::fs::read_to_string(json).ok()?).ok()?;
    if figures.key != text {
        return None;
    }
    let image = image::open(png).ok()?.to_rgba8();
    if image.dimensions() != (width, height) {
        return None;
    }
    let hair_mask = image.pixels().map(|p| p.0[3] > 127).collect();
    let srgb = image.pixels().flat_map(|p| [p.0[0], p.0[1], p.0[2], 255]).collect();
    Some(Reference { srgb, hair_mask, figures })
}

/// The reference for this scene and view: from the cache in `dir`, else rendered and stored.
pub fn get(dir: &Path, content: &SceneContent, settings: &RenderSettings, camera: &Camera, width: u32, height: u32, samples: u32) -> Result<Reference> {
    let truth = truth_settings(settings)?;
    let (stem, text) = key(content, &truth, camera, width, height, samples);
    if let Some(cached) = load(dir, &stem, &text, width, height) {
        return Ok(cached);
    }
    let scene = ReferenceScene::new(content, &truth, camera, width, height)?;
    let mut options = ReferenceOptions::new(&truth, reference::gpu_ao_radius(content, &truth));
    options.samples = samples;
    options.progress = Progress::Terminal;
    let image = reference::render(&scene, &truth, &options)?;
    let figures = Figures { samples: image.samples, noise_flip: image.noise_flip, rays: image.rays, seconds: image.seconds, key: text };
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create the reference cache", dir.display()))?;
    let (png, json) = paths(dir, &stem);
    let with_mask: Vec<u8> = image.srgb.chunks_exact(4).zip(&image.hair_mask).flat_map(|(p, &m)| [p[0], p[1], p[2], if m { 255 } else { 0 }]).collect();
    crate::image_io::write_png(&png, width, height, &with_mask)?;
    std::fs::write(&json, serde_json::to_string_pretty(&figures)? + "\n").with_context(|| format!("{}: cannot write", json.display()))?;
    Ok(Reference { srgb: image.srgb, hair_mask: image.hair_mask, figures })
}
