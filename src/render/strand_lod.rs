//! Strand level of detail (`strand_lod`, off by default for now: at small views it thins the
//! silhouette, see the README): per style and frame, draw the subset of strands a
//! pixel can show. Far away a pixel of dense hair holds hundreds of layers although after a
//! few dozen of alpha 0.5 it no longer changes; the mean layers per covered pixel are
//! estimated from the strands (`crossings.rs`: crossings per length × the hair's depth, with
//! the strands' width where the hair is), and a prefix of the load-time shuffle is drawn so
//! that about `lod_layers` remain. The kept strands are made more opaque so the subset stops
//! the light the whole set would: n·r layers of α' pass (1 − α')^(n·r) = (1 − α)^n of it when
//! 1 − α' = (1 − α)^(1/r). Strands leave one at a time as the camera recedes (a prefix of a
//! random order), and α' follows the ratio continuously, so nothing pops.

use super::camera::Camera;
use super::crossings::StrandCrossings;
use crate::settings::RenderSettings;
use glam::Vec3;

/// Never fewer than this fraction of the strands: a subset this sparse is already opaque.
pub const MIN_RATIO: f32 = 1.0 / 64.0;

/// What a style draws this frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrandLod {
    /// Fraction of the style's strands (before `strand_ratio`) drawn.
    pub ratio: f32,
    /// Opacity of one drawn strand.
    pub alpha: f32,
    /// The estimated mean layers per covered pixel with every strand.
    pub layers: f32,
}

/// The level for a style whose nearest rasterized copy is centred at `center`; `pixel_width`
/// is its strand width in pixel mode and `thickness` its widest strand's thickness.
pub fn choose(settings: &RenderSettings, crossings: &StrandCrossings, camera: &Camera, height: u32, center: Vec3, pixel_width: f32, thickness: f32) -> StrandLod {
    let to_hair = center - camera.eye;
    let width = super::renderer::strand_world_width(settings, camera, height, center, pixel_width, thickness);
    let layers = crossings.layers(to_hair.normalize_or(Vec3::NEG_Z), width);
    let alpha = settings.hair_alpha;
    if !settings.strand_lod || layers <= settings.lod_layers {
        return StrandLod { ratio: 1.0, alpha, layers };
    }
    let ratio = (settings.lod_layers / layers).clamp(MIN_RATIO, 1.0);
    StrandLod { ratio, alpha: 1.0 - (1.0 - alpha).powf(1.0 / ratio), layers }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Mat3;

    /// A cube of side 10 with randomly oriented strands, 4 units of length per unit volume.
    fn cube() -> StrandCrossings {
        StrandCrossings { length_per_volume: 4.0, moments: Mat3::IDENTITY / 3.0, volume: 1000.0, projected_areas: Vec3::splat(100.0) }
    }

    fn camera(distance: f32) -> Camera {
        Camera { eye: Vec3::new(0.0, 0.0, distance), target: Vec3::ZERO, up: Vec3::Y, fov_y: 0.8, aspect: 1.0, near: 0.1, far: 1e4 }
    }

    fn lod(distance: f32, edits: &[&str]) -> StrandLod {
        let mut s = RenderSettings::default();
        s.apply("strand_lod=on").unwrap();
        for e in edits {
            s.apply(e).unwrap();
        }
        choose(&s, &cube(), &camera(distance), 100, Vec3::ZERO, 1.0, 0.05)
    }

    #[test]
    fn far_hair_draws_fewer_more_opaque_strands_that_stop_the_same_light() {
        let near = lod(5.0, &[]);
        assert_eq!(near.ratio, 1.0, "{near:?}");
        let far = lod(200.0, &[]);
        assert!(far.ratio < 0.5 && far.ratio >= MIN_RATIO, "{far:?}");
        // Pixel widths: a pixel's world size grows with distance, and with it the layers.
        assert!((far.layers / lod(100.0, &[]).layers - 2.0).abs() < 1e-3);
        // The kept layers stop what all of them would: (1 - α')^(n r) = (1 - α)^n.
        let n = far.layers;
        let kept = (1.0 - far.alpha).powf(n * far.ratio);
        assert!((kept - 0.5f32.powf(n)).abs() < 1e-4, "{kept}");
        assert_eq!(lod(200.0, &["strand_lod=off"]).ratio, 1.0);
    }

    #[test]
    fn the_ratio_falls_smoothly_with_distance() {
        let mut last = lod(1.0, &[]).ratio;
        for step in 1..400 {
            let r = lod(1.0 + step as f32, &[]).ratio;
            assert!(r <= last + 1e-6, "the ratio rose at {step}");
            assert!(last - r < 0.05, "a jump of {} at {step}", last - r);
            last = r;
        }
    }
}
