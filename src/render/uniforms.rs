//! The per-frame uniform block (`shaders/common/frame.glsl`).

use super::camera::Camera;
use crate::hair::ShadingHints;
use crate::settings::RenderSettings;
use bytemuck::{Pod, Zeroable};
use crate::settings::ShadowMode;
use glam::{Mat4, UVec4, Vec3, Vec4};

/// The reference's Kajiya-Kay exponent (REFERENCE.md §5).
pub const DEFAULT_SPECULAR_EXPONENT: f32 = 80.0;

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct FrameUniforms {
    pub view_proj: Mat4,
    pub light_view_proj: Mat4,
    pub eye: Vec4,
    pub light_direction: Vec4,
    pub light_intensity: Vec4,
    pub hair_tint: Vec4,
    pub shading: Vec4,
    pub viewport: Vec4,
    pub shadow: Vec4,
    pub flags: UVec4,
    pub pool: UVec4,
    pub volume_origin: Vec4,
    pub volume_size: UVec4,
    pub raymarch: Vec4,
    pub ao: Vec4,
    pub volume_flags: UVec4,
    pub volume_color: Vec4,
    pub animation: Vec4,
    pub voxel_scale: Vec4,
}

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
    /// Linked-list pool capacity and nodes per storage chunk.
    pub pool_capacity: u32,
    pub pool_chunk_nodes: u32,
    /// The volume's grid (world min corner, voxel size, voxels per axis).
    pub volume: super::volume::VolumeGrid,
    /// Linear colour of the raymarched surface (the style's mean colour).
    pub volume_color: Vec3,
    /// Animation clock in seconds.
    pub time: f32,
}

/// Resolve a colour/exponent: an explicit setting wins, then the file, then the default.
pub fn specular_exponent(settings: &RenderSettings, hints: &ShadingHints) -> f32 {
    settings.specular_exponent.or(hints.specular_exponent).unwrap_or(DEFAULT_SPECULAR_EXPONENT)
}

impl FrameUniforms {
    pub fn new(
        camera: &Camera,
        settings: &RenderSettings,
        hints: &ShadingHints,
        scene: &SceneInfo,
        width: u32,
        height: u32,
    ) -> Self {
        let light = Vec3::from(settings.light_direction).normalize_or(Vec3::Y);
        let tint = settings.hair_color.map(|c| Vec3::from(c).extend(1.0)).unwrap_or(Vec4::ZERO);
        let light_view_proj = super::camera::light_view_projection(scene.center, scene.radius, light);
        // The light's depth range spans the sphere's diameter: one unit of light depth is 2 radii.
        let occluders_per_depth = settings.shadow_density * 2.0;
        let shadow_mode = match settings.shadows {
            ShadowMode::None => 0,
            ShadowMode::Adsm => 1,
            ShadowMode::Volume => 2,
        };
        let grid = &scene.volume;
        let (step_voxels, max_steps) = grid.raymarch_step(settings.raymarch_steps);
        let volume_tint = settings.hair_color.map(|c| Vec3::from(c).map(srgb_to_linear));
        FrameUniforms {
            view_proj: camera.view_projection(),
            light_view_proj,
            eye: camera.eye.extend(1.0),
            light_direction: light.extend(0.0),
            light_intensity: Vec3::from(settings.light_intensity).extend(0.0),
            hair_tint: tint,
            shading: Vec4::new(
                specular_exponent(settings, hints),
                settings.strand_width,
                settings.hair_alpha,
                1.0 / scene.base_thickness.max(1e-12),
            ),
            viewport: Vec4::new(width as f32, height as f32, 1.0 / width as f32, 1.0 / height as f32),
            shadow: Vec4::new(
                settings.shadow_map_size as f32,
                occluders_per_depth,
                settings.shadow_kernel as f32,
                settings.shadow_stride,
            ),
            flags: UVec4::new(settings.antialiasing as u32, shadow_mode, settings.k_buffer, scene.pool_capacity),
            pool: UVec4::new(scene.pool_chunk_nodes.max(1), settings.lod_dither as u32, 0, 0),
            volume_origin: grid.origin.extend(grid.voxel),
            volume_size: grid.dims.extend(super::volume::OCCUPANCY_CELL),
            raymarch: Vec4::new(settings.isosurface, step_voxels, max_steps as f32, settings.volume_shadow_density),
            ao: Vec4::new(settings.ao_radius, settings.ao_clamp, settings.ao_exponent, settings.ambient_occlusion as u32 as f32),
            volume_flags: UVec4::new(
                settings.empty_space_skipping as u32,
                settings.transmittance_cache as u32,
                settings.early_termination as u32,
                (settings.voxelization == crate::settings::Voxelization::Vertices) as u32,
            ),
            volume_color: volume_tint.unwrap_or(scene.volume_color).extend(1.0),
            animation: Vec4::new(
                scene.time,
                settings.animation_amplitude * scene.hair_radius,
                settings.animate as u32 as f32,
                settings.shading as u32 as f32,
            ),
            voxel_scale: Vec3::splat(64.0 / grid.voxel).extend(0.0),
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
