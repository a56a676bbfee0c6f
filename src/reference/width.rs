//! How wide and how opaque a strand is, in one place: the width rule of both width modes
//! (`width_mode`), the opacity rule, and the screen-space factor that turns "w pixels across
//! the projected line" into a ray-facing ribbon. The GPU side mirrors [`world_width`].

use crate::settings::{RenderSettings, WidthMode};
use glam::Vec3;

/// The full width (world units) of a strand at a point, before the ribbon's screen factor:
///
/// * `pixels`: `pixels` (the style's own width, else `strand_width`) × the world size of one
///   pixel at view depth `depth`: `pixels × 2 · depth · tan(fov_y / 2) / view_height`.
/// * `world`: the point's `thickness` (a `.hair` thickness is the full diameter; files without
///   one get `hair::DEFAULT_THICKNESS`, 0 at the tip) × `thickness_scale`.
///
/// `thickness` is the prepared point's `positions[i].w` (after the tip fade). Along a segment
/// both modes are linear in the segment parameter (depth and thickness are), so a segment's
/// width is the interpolation of its two endpoints' widths.
pub fn world_width(settings: &RenderSettings, style_width: Option<f32>, thickness: f32, depth: f32, fov_y: f32, view_height: u32) -> f32 {
    match settings.width_mode {
        WidthMode::Pixels => {
            let pixels = style_width.unwrap_or(settings.strand_width);
            pixels * 2.0 * depth.max(0.0) * (fov_y * 0.5).tan() / view_height as f32
        }
        WidthMode::World => thickness.max(0.0) * settings.thickness_scale,
    }
}

/// The opacity a ray sees when it meets a strand (line coverage excluded: the reference gets
/// coverage from sampling the pixel's area):
///
/// * `pixels`: colour alpha × `hair_alpha` × tip fade, where fade = min(thickness / the style's
///   largest thickness, 1) — as the GPU's strand fragment computes it.
/// * `world`: colour alpha × `hair_alpha`; the width tapers to 0 at a faded tip instead.
///
/// With `transparency=off` the GPU draws strands with opacity 1 in place of `hair_alpha`; so
/// does this.
pub fn strand_alpha(settings: &RenderSettings, color_alpha: f32, fade: f32) -> f32 {
    let hair_alpha = if settings.transparency { settings.hair_alpha } else { 1.0 };
    let fade = match settings.width_mode {
        WidthMode::Pixels => fade.clamp(0.0, 1.0),
        WidthMode::World => 1.0,
    };
    (color_alpha * hair_alpha * fade).clamp(0.0, 1.0)
}

/// Pixel mode: the width of a ray-facing ribbon whose projection is `world_width` pixels wide
/// *across the projected line* (what the GPU's line coverage measures) is `world_width` times
/// this factor, cos φ, where φ is the angle between the view axis `forward` and the plane
/// through the eye and the segment (`p0`, direction `e`): 1 for a strand through the view's
/// centre, cos(half the field of view) for one across the edge of the view.
pub fn screen_factor(eye: Vec3, forward: Vec3, p0: Vec3, e: Vec3) -> f32 {
    let m = (p0 - eye).cross(e);
    let len = m.length();
    if len <= 0.0 || !len.is_finite() {
        return 1.0;
    }
    let sin = (m / len).dot(forward);
    (1.0 - sin * sin).max(0.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_modes() {
        let mut s = RenderSettings::default();
        s.apply("strand_width=2").unwrap();
        // 2 pixels at depth 10 with a 90° field of view over 100 rows: 2 · 2 · 10 · 1 / 100.
        let w = world_width(&s, None, 0.3, 10.0, std::f32::consts::FRAC_PI_2, 100);
        assert!((w - 0.4).abs() < 1e-6, "{w}");
        assert!((world_width(&s, Some(1.0), 0.3, 10.0, std::f32::consts::FRAC_PI_2, 100) - 0.2).abs() < 1e-6);
        assert!((strand_alpha(&s, 0.5, 0.5) - 0.125).abs() < 1e-6);
        s.apply("width_mode=world").unwrap();
        s.apply("thickness_scale=3").unwrap();
        assert!((world_width(&s, None, 0.3, 10.0, 1.0, 100) - 0.9).abs() < 1e-6);
        assert!((strand_alpha(&s, 0.5, 0.5) - 0.25).abs() < 1e-6);
        s.apply("transparency=off").unwrap();
        assert!((strand_alpha(&s, 0.5, 0.5) - 0.5).abs() < 1e-6);
    }

    #[test]
    fn the_screen_factor_is_the_cosine_off_axis() {
        let eye = Vec3::ZERO;
        let forward = -Vec3::Z;
        // A vertical strand straight ahead: 1. At 30° to the right: cos 30°.
        assert!((screen_factor(eye, forward, Vec3::new(0.0, 0.0, -5.0), Vec3::Y) - 1.0).abs() < 1e-6);
        let p = Vec3::new(30f32.to_radians().tan(), 0.0, -1.0) * 5.0;
        assert!((screen_factor(eye, forward, p, Vec3::Y) - 30f32.to_radians().cos()).abs() < 1e-5);
        // A horizontal strand at the same place lies in a plane containing the axis: 1.
        assert!((screen_factor(eye, forward, p, Vec3::X) - 1.0).abs() < 1e-5);
    }
}
