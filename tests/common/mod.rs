//! Shared test plumbing: every test renders real frames through Vulkan on lavapipe with the
//! validation layer on, and fails on any validation error (teardown included).
#![allow(dead_code)]

pub mod kittest;
pub mod processes;

use glam::Vec3;
use std::path::PathBuf;
use std::sync::Arc;
use vkhr::gpu::{ContextOptions, GpuContext, ValidationCounts};
use vkhr::hair::{HairStyle, PreparedHair};
use vkhr::render::camera::Camera;
use vkhr::render::{FrameOutput, Renderer, Submission};
use vkhr::settings::RenderSettings;

pub fn shared_assets() -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/assets/tressfx");
    assert!(dir.is_dir(), "the TressFX test assets are missing at {}", dir.display());
    dir
}

/// A validated context on lavapipe (unless VK_DRIVER_FILES says otherwise).
pub fn context() -> Arc<GpuContext> {
    let options = ContextOptions { validate: true, ..Default::default() };
    Arc::new(GpuContext::new(&options).expect("a Vulkan device with the validation layer"))
}

/// Everything a render test needs to look at afterwards.
pub struct Rendered {
    pub output: FrameOutput,
    pub pixels: Vec<u8>,
    pub width: u32,
    pub height: u32,
    pub camera: Camera,
    pub prepared: PreparedHair,
}

impl Rendered {
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 4] {
        let i = ((y * self.width + x) * 4) as usize;
        self.pixels[i..i + 4].try_into().unwrap()
    }

    /// Pixels whose colour differs from `background` (8-bit sRGB).
    pub fn count_not(&self, background: [u8; 3]) -> u64 {
        self.pixels.chunks_exact(4).filter(|p| p[..3] != background).count() as u64
    }
}

/// Render `style` once per settings entry on one renderer and check validation at the end.
pub fn render_many(
    style: &HairStyle,
    settings: &[RenderSettings],
    width: u32,
    height: u32,
    distance_radii: Option<f32>,
) -> Vec<Rendered> {
    let ctx = context();
    let validation: Arc<ValidationCounts> = ctx.validation.clone();
    let prepared = drawn(style);
    let mut results = Vec::new();
    {
        let aspect = width as f32 / height as f32;
        let (center, radius) = vkhr::render::framing_sphere(&prepared, &settings[0]);
        let first = Camera::framing(center, radius, distance_radii, &settings[0], aspect);
        let mut renderer =
            Renderer::new(ctx, &prepared, &style.shading, &settings[0], &first, width, height).expect("renderer");
        for s in settings {
            let (center, radius) = vkhr::render::framing_sphere(&prepared, s);
            let camera = Camera::framing(center, radius, distance_radii, s, aspect);
            let output = renderer.render(s, &camera, Submission::PerPass, true).expect("frame");
            let pixels = output.pixels.clone().unwrap();
            results.push(Rendered { output, pixels, width, height, camera, prepared: prepared.clone() });
        }
    }
    assert_no_validation_errors(&validation);
    results
}

/// `style` prepared as the viewer and `--headless` draw it: shuffled, in the strand level of
/// detail's order.
pub fn drawn(style: &HairStyle) -> PreparedHair {
    vkhr::hair::prepare::prepare_for_drawing(style, vkhr::input::STRAND_ORDER_SEED, None, glam::DVec3::ZERO)
}

pub fn render(style: &HairStyle, settings: &RenderSettings, width: u32, height: u32) -> Rendered {
    render_many(style, std::slice::from_ref(settings), width, height, None).pop().unwrap()
}

/// Mean absolute difference of two 8-bit images, in 8-bit units over every channel.
pub fn mae(a: &[u8], b: &[u8]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (*x as f64 - *y as f64).abs()).sum::<f64>() / a.len() as f64
}

/// Mean linear light of an RGBA8 sRGB image's pixels inside `mask`, from the red channel (the
/// shading modes that show one term alone are grey).
pub fn mean_linear_red(image: &[u8], mask: &[bool]) -> f64 {
    let (sum, n) = image.chunks_exact(4).zip(mask).filter(|(_, &m)| m).fold((0.0, 0usize), |(s, n), (p, _)| {
        (s + vkhr::render::uniforms::srgb_to_linear(p[0] as f32 / 255.0) as f64, n + 1)
    });
    sum / n.max(1) as f64
}

pub fn assert_no_validation_errors(validation: &ValidationCounts) {
    assert_eq!(validation.errors(), 0, "validation errors: {:#?}", validation.messages());
}

pub fn background_u8(settings: &RenderSettings) -> [u8; 3] {
    settings.background.map(|c| (c.clamp(0.0, 1.0) * 255.0).round() as u8)
}

/// A style of straight single-segment strands, each with its own colour.
pub fn segments_style(segments: &[(Vec3, Vec3, Vec3)]) -> HairStyle {
    let mut points = Vec::new();
    let mut colors = Vec::new();
    for &(a, b, c) in segments {
        points.extend([a, b]);
        colors.extend([c, c]);
    }
    HairStyle {
        name: "test".into(),
        strand_segments: vec![1; segments.len()],
        points,
        thickness: None,
        transparency: None,
        colors: Some(colors),
        default_thickness: vkhr::hair::DEFAULT_THICKNESS,
        default_transparency: 0.0,
        default_color: vkhr::hair::DEFAULT_COLOR,
        info: String::new(),
        shading: Default::default(),
    }
}

/// Render a scene (several styles and meshes) with `camera` once per settings entry on one
/// renderer; validation is checked at the end.
pub fn render_scene(content: &vkhr::render::SceneContent, settings: &[RenderSettings], camera: &Camera, width: u32, height: u32) -> Vec<Rendered> {
    let ctx = context();
    let validation: Arc<ValidationCounts> = ctx.validation.clone();
    let mut results = Vec::new();
    {
        let mut renderer = Renderer::for_scene(ctx, &content.refs(), &content.meshes, &settings[0], camera, width, height).expect("renderer");
        for s in settings {
            let output = renderer.render(s, camera, Submission::PerPass, true).expect("frame");
            let pixels = output.pixels.clone().unwrap();
            let prepared = content.styles[0].hair.clone();
            results.push(Rendered { output, pixels, width, height, camera: *camera, prepared });
        }
    }
    assert_no_validation_errors(&validation);
    results
}

/// A square patch of `side` x `side` straight strands hanging down from y = `top`, centred on
/// `center` (x, z), `length` long with `segments` segments, all one colour.
pub fn patch_style(center: Vec3, side: u32, spacing: f32, length: f32, segments: u32, color: Vec3) -> HairStyle {
    let mut points = Vec::new();
    for i in 0..side {
        for j in 0..side {
            let x = center.x + (i as f32 - (side - 1) as f32 * 0.5) * spacing;
            let z = center.z + (j as f32 - (side - 1) as f32 * 0.5) * spacing;
            for k in 0..=segments {
                points.push(Vec3::new(x, center.y - length * k as f32 / segments as f32, z));
            }
        }
    }
    let n = points.len();
    HairStyle {
        name: "patch".into(),
        strand_segments: vec![segments; (side * side) as usize],
        points,
        thickness: None,
        transparency: None,
        colors: Some(vec![color; n]),
        default_thickness: vkhr::hair::DEFAULT_THICKNESS,
        default_transparency: 0.0,
        default_color: vkhr::hair::DEFAULT_COLOR,
        info: String::new(),
        shading: Default::default(),
    }
}
