//! The per-frame uniform block (`shaders/common/frame.glsl`).

use super::camera::Camera;
use crate::hair::ShadingHints;
use crate::settings::RenderSettings;
use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec3, Vec4};

/// The reference's Kajiya-Kay exponent (REFERENCE.md §5).
pub const DEFAULT_SPECULAR_EXPONENT: f32 = 80.0;

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct FrameUniforms {
    pub view_proj: Mat4,
    pub eye: Vec4,
    pub light_direction: Vec4,
    pub light_intensity: Vec4,
    pub hair_tint: Vec4,
    pub shading: Vec4,
    pub viewport: Vec4,
}

/// Resolve a colour/exponent: an explicit setting wins, then the file, then the default.
pub fn specular_exponent(settings: &RenderSettings, hints: &ShadingHints) -> f32 {
    settings.specular_exponent.or(hints.specular_exponent).unwrap_or(DEFAULT_SPECULAR_EXPONENT)
}

impl FrameUniforms {
    pub fn new(camera: &Camera, settings: &RenderSettings, hints: &ShadingHints, width: u32, height: u32) -> Self {
        let light = Vec3::from(settings.light_direction).normalize_or(Vec3::Y);
        let tint = settings.hair_color.map(|c| Vec3::from(c).extend(1.0)).unwrap_or(Vec4::ZERO);
        FrameUniforms {
            view_proj: camera.view_projection(),
            eye: camera.eye.extend(1.0),
            light_direction: light.extend(0.0),
            light_intensity: Vec3::from(settings.light_intensity).extend(0.0),
            hair_tint: tint,
            shading: Vec4::new(specular_exponent(settings, hints), settings.strand_width, 1.0, 0.0),
            viewport: Vec4::new(width as f32, height as f32, 1.0 / width as f32, 1.0 / height as f32),
        }
    }
}

/// sRGB (0..1) to linear light, as `shaders/common/color.glsl` does it.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}

/// Linear light to sRGB (0..1), as the composite pass does it.
pub fn linear_to_srgb(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.0031308 { c * 12.92 } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 }
}
