//! The per-frame uniform block (`shaders/common/frame.glsl`).

use super::camera::Camera;
use crate::hair::ShadingHints;
use crate::settings::RenderSettings;
use crate::settings::{ShadowMode, VolumeShading, WidthMode};
use crate::shader_interface::{shadow_mode, OCCUPANCY_CELL, VOXEL_FIXED_ONE};
use bytemuck::{Pod, Zeroable};
use glam::{Vec3, Vec4};

/// The reference program's Kajiya-Kay exponent (its `hair_style.cc` hard-codes 80).
pub const DEFAULT_SPECULAR_EXPONENT: f32 = 80.0;

pub use crate::shader_interface::FrameBlock as FrameUniforms;

// SAFETY: `FrameBlock` is repr(C) and made only of f32 and u32 arrays whose sizes are
// multiples of 16 bytes, so it has no padding and every bit pattern is valid.
unsafe impl Zeroable for FrameUniforms {}
// SAFETY: as above; it is also Copy and 'static.
unsafe impl Pod for FrameUniforms {}

/// What the frame knows besides the camera and the settings.
#[derive(Clone, Copy, Debug)]
pub struct SceneInfo {
    /// Bounding sphere of the hair and its copies (the light's view covers it).
    pub center: Vec3,
    pub radius: f32,
    /// Bounding radius of one copy of the hair.
    pub hair_radius: f32,
    /// The thickness at which a strand is fully opaque (the style's largest).
    pub base_thickness: f32,
    /// Linked-list pool capacity.
    pub pool_capacity: u32,
    /// The volume's grid (world min corner, voxel size, voxels per axis).
    pub volume: super::volume::VolumeGrid,
    /// Linear colour of the raymarched surface (the style's mean colour).
    pub volume_color: Vec3,
    /// Animation clock in seconds.
    pub time: f32,
    /// Strands crossed per unit length inside the hair (ADSM's `shadow_density=auto`).
    pub crossings: super::crossings::StrandCrossings,
    /// Its segments' length and bend, what the compute rasterizer's chords follow.
    pub segment_shape: super::segment_lod::SegmentShape,
}

/// A shadow model as the shaders name it.
pub fn shadow_mode_value(mode: ShadowMode) -> u32 {
    match mode {
        ShadowMode::None => shadow_mode::NONE,
        ShadowMode::Adsm => shadow_mode::ADSM,
        ShadowMode::Volume => shadow_mode::VOLUME,
    }
}

/// Resolve a colour/exponent: an explicit setting wins, then the file, then the default.
pub fn specular_exponent(settings: &RenderSettings, hints: &ShadingHints) -> f32 {
    settings.specular_exponent.or(hints.specular_exponent).unwrap_or(DEFAULT_SPECULAR_EXPONENT)
}

/// `x` rounded to 12 significant bits (a relative change under 2^-12). The automatic ADSM
/// density follows the camera's distance to the hair, which an orbit keeps but recomputes with
/// rounding: kept to fewer bits, it stays the same, and so does the light the vertex light
/// cache holds (vertex_light.rs; three copies orbited relit every frame over one ulp).
fn steady(x: f32) -> f32 {
    const DROPPED_BITS: u32 = 23 - 12;
    if !x.is_finite() || x <= 0.0 {
        return x;
    }
    f32::from_bits((x.to_bits() + (1 << (DROPPED_BITS - 1))) & !((1 << DROPPED_BITS) - 1))
}

impl FrameUniforms {
    /// The uniforms of one style's frame; `pixel_width` is its strand width in pixel mode (the
    /// scene entry's own, else `strand_width`), which the ADSM density is estimated with.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        camera: &Camera,
        settings: &RenderSettings,
        hints: &ShadingHints,
        scene: &SceneInfo,
        width: u32,
        height: u32,
        pixel_width: f32,
    ) -> Self {
        let light = Vec3::from(settings.light_direction).normalize_or(Vec3::Y);
        let tint = settings.hair_color.map(|c| Vec3::from(c).extend(1.0)).unwrap_or(Vec4::ZERO);
        let light_view_proj = super::camera::light_view_projection(scene.center, scene.radius, light);
        // The light's depth range spans its box: one unit of light depth is 2 (boxed) radii.
        let light_depth = 2.0 * scene.radius * super::camera::LIGHT_BOX_MARGIN;
        let occluders_per_depth = match settings.shadow_density {
            Some(per_radius) => per_radius * light_depth / scene.hair_radius.max(1e-12),
            None => {
                // The strands' width where the hair is.
                let width = super::renderer::strand_world_width(settings, camera, height, scene.center, pixel_width, scene.base_thickness);
                steady(scene.crossings.per_length(light, width) * light_depth)
            }
        };
        let shadows = shadow_mode_value(settings.shadows);
        let grid = &scene.volume;
        let (step_voxels, max_steps) = grid.raymarch_step(settings.raymarch_steps);
        let volume_tint = settings.hair_color.map(|c| Vec3::from(c).map(srgb_to_linear));
        let v4 = |v: Vec4| v.to_array();
        FrameUniforms {
            view_proj: camera.view_projection().to_cols_array(),
            light_view_proj: light_view_proj.to_cols_array(),
            eye: v4(camera.eye.extend(1.0)),
            light_direction: v4(light.extend(0.0)),
            light_intensity: v4(Vec3::from(settings.light_intensity).extend(0.0)),
            hair_tint: v4(tint),
            shading: [specular_exponent(settings, hints), pixel_width, settings.hair_alpha, 1.0 / scene.base_thickness.max(1e-12)],
            viewport: [width as f32, height as f32, 1.0 / width as f32, 1.0 / height as f32],
            shadow: [settings.shadow_map_size as f32, occluders_per_depth, settings.shadow_kernel as f32, settings.shadow_stride],
            flags: [settings.antialiasing as u32, shadows, 0, scene.pool_capacity],
            pool: [0, settings.lod_dither as u32, 0, 0],
            volume_origin: v4(grid.origin.extend(grid.voxel)),
            volume_size: grid.dims.extend(OCCUPANCY_CELL).to_array(),
            raymarch: [step_voxels, max_steps as f32, (settings.volume_shading == VolumeShading::Lobes) as u32 as f32, shadows as f32],
            ao: [settings.ao_radius * scene.hair_radius, settings.ambient_occlusion as u32 as f32, 0.0, 0.0],
            widths: [
                (settings.width_mode == WidthMode::World) as u32 as f32,
                2.0 * (camera.fov_y * 0.5).tan() / height as f32,
                scene.base_thickness * settings.thickness_scale,
                pixel_width,
            ],
            view_forward: v4((camera.target - camera.eye).normalize_or(Vec3::NEG_Z).extend(0.0)),
            volume_flags: [
                settings.empty_space_skipping as u32,
                settings.transmittance_cache as u32,
                settings.early_termination as u32,
                (settings.voxelization == crate::settings::Voxelization::Vertices) as u32,
            ],
            volume_color: v4(volume_tint.unwrap_or(scene.volume_color).extend(1.0)),
            animation: [
                scene.time,
                settings.animation_amplitude * scene.hair_radius,
                settings.animate as u32 as f32,
                shading_mode_value(settings.shading) as f32,
            ],
            voxel_scale: v4(Vec3::splat(VOXEL_FIXED_ONE as f32 / grid.voxel).extend(super::strand_lod::ALL_STRANDS)),
            // All strands at their own opacity; the frame sets the level of detail.
            lod: [settings.hair_alpha, 1.0, 0.0, 0.0],
        }
    }
}

/// `shading` as the shaders' `SHADE_*` value.
pub fn shading_mode_value(mode: crate::settings::ShadingMode) -> u32 {
    use crate::settings::ShadingMode as M;
    use crate::shader_interface::shading_mode as S;
    match mode {
        M::KajiyaKay => S::KAJIYA_KAY,
        M::Occlusion => S::OCCLUSION,
        M::Shadows => S::SHADOWS,
        M::Ao => S::AO,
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

#[cfg(test)]
mod tests {
    use super::steady;

    #[test]
    fn steady_values_move_by_under_a_4096th_and_ignore_the_last_bits() {
        for x in [1e-6f32, 0.3, 1.0, 11330.203, 7.5e8] {
            let s = steady(x);
            assert!(((s - x) / x).abs() <= 1.0 / 4096.0, "{x} -> {s}");
            assert_eq!(steady(s), s, "{x}: steady twice");
            // One ulp either way, away from a rounding boundary, gives the same value.
            let up = f32::from_bits(s.to_bits() + 1);
            let down = f32::from_bits(s.to_bits() - 1);
            assert_eq!((steady(up), steady(down)), (s, s), "{x}");
        }
        // The orbit that relit every frame: 11330.203 against 11330.204.
        assert_eq!(steady(11330.203), steady(11330.204));
        assert_eq!(steady(0.0), 0.0);
        assert_eq!(steady(f32::INFINITY), f32::INFINITY);
    }
}
