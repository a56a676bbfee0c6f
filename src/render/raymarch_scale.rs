//! How many rays the raymarcher casts (`raymarch_resolution`). The volume holds about a voxel
//! per two pixels of the hair on screen, and closer than about three radii its resolution is
//! capped, so a voxel covers several pixels: one ray per pixel then samples the volume more
//! finely than it varies. Where one copy is raymarched alone (nothing to sort: the direct
//! path), the march can cast one ray per `COARSE_SCALE`² pixels into a smaller target, which
//! the composite upsamples bilinearly (shaders/composite/composite.comp). Against the
//! reference renderer at 1280x720 (`vkhr bench --preset rays`), where `auto` marches coarse
//! FLIP inside the hair moved by at most +0.0014 for a quarter of the rays; forced coarse
//! where a voxel covers under two pixels, by up to +0.0022 (README "Measured: the coarse
//! raymarch").

use super::camera::Camera;
use crate::settings::{RaymarchResolution, RenderSettings};
use glam::Vec3;

/// Pixels per coarse ray along each axis.
pub const COARSE_SCALE: u32 = 2;

/// `auto` marches coarse where a voxel at the hair's centre covers at least this many pixels
/// across: a coarse ray per voxel or closer, so the rays still sample every voxel.
pub const COARSE_MIN_VOXEL_PIXELS: f32 = COARSE_SCALE as f32;

/// Pixels across one voxel of side `voxel` centred at `center`, seen by `camera` in a view
/// `height` pixels tall.
pub fn voxel_pixels(camera: &Camera, height: u32, voxel: f32, center: Vec3) -> f32 {
    let forward = (camera.target - camera.eye).normalize_or(Vec3::NEG_Z);
    let depth = (center - camera.eye).dot(forward).max(camera.near);
    voxel * height as f32 / (2.0 * depth * (camera.fov_y * 0.5).tan())
}

/// Pixels per ray along each axis (1 or `COARSE_SCALE`): coarse only on the direct path (the
/// linked list sorts each ray's own fragment) and without meshes (a coarse ray's colour would
/// spread over a mesh's edge); `voxel_pixels` is the volume's voxel on screen at the hair's
/// centre.
pub fn choose(settings: &RenderSettings, direct: bool, meshes: bool, voxel_pixels: f32) -> u32 {
    if !direct || meshes {
        return 1;
    }
    match settings.raymarch_resolution {
        RaymarchResolution::Full => 1,
        RaymarchResolution::Coarse => COARSE_SCALE,
        RaymarchResolution::Auto if voxel_pixels >= COARSE_MIN_VOXEL_PIXELS => COARSE_SCALE,
        RaymarchResolution::Auto => 1,
    }
}

/// The coarse target's side for a view side of `pixels`.
pub fn coarse_side(pixels: u32) -> u32 {
    pixels.div_ceil(COARSE_SCALE).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(value: &str) -> RenderSettings {
        let mut s = RenderSettings::default();
        s.apply(&format!("raymarch_resolution={value}")).unwrap();
        s
    }

    #[test]
    fn auto_marches_coarse_where_a_voxel_covers_two_pixels() {
        let auto = settings("auto");
        assert_eq!(choose(&auto, true, false, 3.4), COARSE_SCALE);
        assert_eq!(choose(&auto, true, false, 2.0), COARSE_SCALE);
        assert_eq!(choose(&auto, true, false, 1.99), 1);
        // The linked list and meshes keep one ray per pixel, whatever the setting.
        for value in ["auto", "coarse", "full"] {
            assert_eq!(choose(&settings(value), false, false, 10.0), 1, "{value}");
            assert_eq!(choose(&settings(value), true, true, 10.0), 1, "{value}");
        }
        assert_eq!(choose(&settings("coarse"), true, false, 0.1), COARSE_SCALE);
        assert_eq!(choose(&settings("full"), true, false, 10.0), 1);
        assert_eq!((coarse_side(1280), coarse_side(721), coarse_side(1)), (640, 361, 1));
    }

    #[test]
    fn a_voxel_on_screen_follows_the_projection() {
        // 45°: a view 720 pixels tall spans 2 tan(22.5°) d = 0.828 d at depth d.
        let camera = Camera { eye: Vec3::new(0.0, 0.0, 10.0), target: Vec3::ZERO, up: Vec3::Y, fov_y: 45f32.to_radians(), aspect: 16.0 / 9.0, near: 0.1, far: 100.0 };
        let expected = 0.5 * 720.0 / (2.0 * 10.0 * 22.5f32.to_radians().tan());
        assert!((voxel_pixels(&camera, 720, 0.5, Vec3::ZERO) - expected).abs() < 1e-3);
        // Depth is along the view, not the distance: a centre off the axis is as deep.
        assert!((voxel_pixels(&camera, 720, 0.5, Vec3::new(3.0, 0.0, 0.0)) - expected).abs() < 1e-3);
        assert!((voxel_pixels(&camera, 720, 0.5, Vec3::new(0.0, 0.0, -10.0)) - expected / 2.0).abs() < 1e-3);
    }
}
