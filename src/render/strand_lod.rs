//! Strand level of detail (`strand_lod`): per style and frame, draw the subset of strands a
//! pixel can show. Far away a pixel of dense hair holds hundreds of layers although after a
//! few dozen of alpha 0.5 it no longer changes; the mean layers per covered pixel are
//! estimated from the strands (`crossings.rs`: crossings per length × the hair's depth, with
//! the strands' width where the hair is), and the target ratio `lod_layers / layers` picks a
//! prefix of the load-time LOD order (`hair/lod_order.rs`): each strand is kept with
//! probability r = target / f, f its factor (how much deeper than the mean the hair is where it
//! lies, weighted by how deep below the hair's surface it lies: `hair/lod_order.rs`), so dense
//! parts and inner strands thin, and a thin part (a tip, an edge) keeps its strands.
//! Each kept strand is made more opaque so the subset stops the light the whole set would:
//! n·r layers of α' pass (1 − α')^(n·r) = (1 − α)^n of it when 1 − α' = (1 − α)^(1/r). The
//! shaders raise each fragment's whole opacity a (alpha × coverage × tip fade) so, not the
//! alpha before the coverage: a pixel a strand covers in part (most of an anti-aliased band)
//! then passes (1 − a)^(1/r) as the strands it stands for would, where 1 − α'·c let through
//! more (`opacity`).
//! Strands leave one at a time as the camera recedes (a prefix of a fixed order), and α'
//! follows the target continuously, so nothing pops.

use super::camera::Camera;
use super::crossings::StrandCrossings;
use crate::settings::RenderSettings;
use glam::Vec3;

pub use crate::shader_interface::STRAND_LOD_MIN_RATIO as MIN_RATIO;

/// The target the shaders read where every strand is drawn (a finite stand-in for infinity:
/// target / factor stays finite in f32).
pub const ALL_STRANDS: f32 = 1e30;

/// What a style draws this frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrandLod {
    /// Kept layers over the estimated mean layers per covered pixel: a strand of density
    /// factor f keeps with probability clamp(target / f, MIN_RATIO, 1) (`ALL_STRANDS`: off).
    pub target: f32,
    /// The estimated mean layers per covered pixel with every strand.
    pub layers: f32,
}

impl StrandLod {
    pub const ALL: StrandLod = StrandLod { target: ALL_STRANDS, layers: 0.0 };

    /// The opacity of one drawn strand of density factor `factor` where it covers a pixel.
    pub fn alpha(&self, hair_alpha: f32, factor: f32) -> f32 {
        self.opacity(hair_alpha, factor)
    }

    /// What a fragment of opacity `opacity` (alpha × coverage × tip fade) of a drawn strand of
    /// density factor `factor` becomes, as shaders/common/strand_lod.glsl computes it.
    pub fn opacity(&self, opacity: f32, factor: f32) -> f32 {
        let kept = self.kept(factor);
        if kept >= 1.0 {
            opacity
        } else {
            1.0 - (1.0 - opacity).max(0.0).powf(1.0 / kept)
        }
    }

    /// The share of the strands of density factor `factor` that is drawn.
    pub fn kept(&self, factor: f32) -> f32 {
        (self.target / factor.max(1e-3)).clamp(MIN_RATIO, 1.0)
    }

    /// The four floats the compute rasterizer reads for one drawn copy: strands drawn, the
    /// hair alpha, the target ratio, and segments per chord (`segment_lod.rs`).
    pub fn copy_uniforms(&self, strands: u32, hair_alpha: f32, segments_per_chord: u32) -> [f32; 4] {
        [strands as f32, hair_alpha, self.target, segments_per_chord as f32]
    }
}

/// The level for a style whose nearest rasterized copy is centred at `center`; `pixel_width`
/// is its strand width in pixel mode and `thickness` its widest strand's thickness.
pub fn choose(settings: &RenderSettings, crossings: &StrandCrossings, camera: &Camera, height: u32, center: Vec3, pixel_width: f32, thickness: f32) -> StrandLod {
    let view = (center - camera.eye).normalize_or(Vec3::NEG_Z);
    let width = super::renderer::strand_world_width(settings, camera, height, center, pixel_width, thickness);
    from_layers(settings, crossings.layers(view, width))
}

/// The level a style's volume is voxelized at: every strand where the hair is static (it is
/// built once), and moving hair (`animate`, voxelized every frame) from a subset, each strand
/// weighted by its inverse kept share so the density stays (shaders/volume/voxel.glsl). The
/// subset holds at least what the camera draws (`drawn`: the nearest rasterized copy's level,
/// if any) and `lod_layers` strand layers in a column one voxel (`voxel`, the grid's side)
/// wide through the hair, along the view and towards the light: a ray reads the volume
/// through such a column (trilinear filtering spreads it over about a voxel), so its optical
/// depth sums at least that many kept strands, as a pixel of drawn strands does.
pub fn choose_for_volume(settings: &RenderSettings, crossings: &StrandCrossings, drawn: Option<&StrandLod>, voxel: f32, view: Vec3, light: Vec3) -> StrandLod {
    if !settings.animate {
        return StrandLod::ALL;
    }
    let along = |d: Vec3| crossings.layers(d.normalize_or(Vec3::NEG_Z), voxel);
    let own = from_layers(settings, along(view).min(along(light)));
    StrandLod { target: drawn.map_or(own.target, |d| own.target.max(d.target)), ..own }
}

/// The level for a style's shadow map, the subset a texel of it can show (`lod_layers` layers
/// per texel along the light): `line_width` is the strands' world width in the map. The map
/// keeps only the first strand over each texel, so ADSM counts the rest from it; a sparser
/// subset finds that first strand deeper (`shadow_map_gap` below gives by how much).
pub fn choose_for_shadow_map(settings: &RenderSettings, crossings: &StrandCrossings, light: Vec3, line_width: f32) -> StrandLod {
    from_layers(settings, crossings.layers(light.normalize_or(Vec3::Y), line_width))
}

/// How much deeper (in light depth) the first strand of a shadow map drawn from a share r of
/// the strands lies than the whole set's, where strands cross a light ray
/// `occluders_per_depth` (ρ) per unit depth: the first of the whole set lies an exponential
/// depth of rate ρ behind the hair's surface, the first of the subset one of rate r·ρ. ADSM
/// counts from that much nearer the light. The gap is the difference of their medians,
/// ln 2 · (1/r − 1) / ρ, not of their means, (1/r − 1) / ρ: the subset's depth is skewed
/// (long-tailed), and a shift by the mean put 63% of the texels' first strands in front of the
/// hair's surface, which darkened the lit strands there (the default view with shadows alone
/// 32% darker than every strand; `lod_layers` 16 far worse: README "Measured: the shadow
/// map's gap").
pub fn shadow_map_gap(level: &StrandLod, occluders_per_depth: f32) -> f32 {
    let kept = level.target.clamp(MIN_RATIO, 1.0);
    if occluders_per_depth > 0.0 && kept < 1.0 {
        std::f32::consts::LN_2 * (1.0 / kept - 1.0) / occluders_per_depth
    } else {
        0.0
    }
}

fn from_layers(settings: &RenderSettings, layers: f32) -> StrandLod {
    if !settings.strand_lod || layers.is_nan() || layers <= 0.0 {
        return StrandLod { target: ALL_STRANDS, layers };
    }
    StrandLod { target: (settings.lod_layers / layers).min(ALL_STRANDS), layers }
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
        // The distances below are chosen for 16 layers (the arithmetic holds at any).
        s.apply("strand_lod=on").unwrap();
        s.apply("lod_layers=16").unwrap();
        for e in edits {
            s.apply(e).unwrap();
        }
        choose(&s, &cube(), &camera(distance), 100, Vec3::ZERO, 1.0, 0.05)
    }

    /// Strands along a light ray at `density` per unit depth (a Poisson process), each in the
    /// map's subset with probability `kept`: the depth of the first of all and of the first kept.
    fn first_occluders(density: f64, kept: f64, rays: usize) -> (Vec<f64>, Vec<f64>) {
        let mut rng = crate::hair::rng::Rng::new(7);
        let (mut all, mut subset) = (Vec::with_capacity(rays), Vec::with_capacity(rays));
        for _ in 0..rays {
            let mut depth = 0.0;
            let mut first = None;
            loop {
                depth += -(1.0 - unit(&mut rng)).ln() / density;
                first.get_or_insert(depth);
                if unit(&mut rng) < kept {
                    break;
                }
            }
            all.push(first.unwrap());
            subset.push(depth);
        }
        (all, subset)
    }

    fn unit(rng: &mut crate::hair::rng::Rng) -> f64 {
        (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn median(mut v: Vec<f64>) -> f64 {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    }

    #[test]
    fn the_shadow_maps_gap_is_how_much_deeper_the_subsets_median_first_strand_lies() {
        let density = 40.0;
        for kept in [0.5f32, 0.25, 0.1] {
            let (all, subset) = first_occluders(density as f64, kept as f64, 200_000);
            let measured = median(subset) - median(all);
            let gap = shadow_map_gap(&StrandLod { target: kept, layers: 100.0 }, density) as f64;
            assert!((gap / measured - 1.0).abs() < 0.03, "kept {kept}: gap {gap}, simulated {measured}");
        }
        assert_eq!(shadow_map_gap(&StrandLod::ALL, density), 0.0);
        assert_eq!(shadow_map_gap(&StrandLod { target: 0.5, layers: 10.0 }, 0.0), 0.0);
    }

    #[test]
    fn moving_hair_voxelizes_lod_layers_per_voxel_column_and_at_least_what_is_drawn() {
        let settings = |edits: &[&str]| {
            let mut s = RenderSettings::default();
            for e in ["strand_lod=on", "lod_layers=32", "animate=on"].iter().chain(edits) {
                s.apply(e).unwrap();
            }
            s
        };
        let (view, light) = (Vec3::NEG_Z, Vec3::Y);
        // The cube is 10 deep along any axis: a column 2 wide meets 4 × 2 × √(2/3) × 10 strands.
        let column = 4.0 * 2.0 * (2.0f32 / 3.0).sqrt() * 10.0;
        let moving = choose_for_volume(&settings(&[]), &cube(), None, 2.0, view, light);
        assert!((moving.target - 32.0 / column).abs() < 1e-3, "{moving:?} against {}", 32.0 / column);
        // A finer grid needs more of the strands (a column meets fewer), all below 32 layers.
        assert!((choose_for_volume(&settings(&[]), &cube(), None, 1.0, view, light).target - 64.0 / column).abs() < 1e-3);
        assert!(choose_for_volume(&settings(&[]), &cube(), None, 0.5, view, light).target >= 1.0);
        // The shallower of the two directions decides: along (1, 2, 1) the cube's mean depth
        // is 10 × √6 / 4, so the column meets fewer strands and more of them are kept.
        let tilted = choose_for_volume(&settings(&[]), &cube(), None, 2.0, view, Vec3::new(1.0, 2.0, 1.0));
        assert!((tilted.target - 32.0 / (column * 6.0f32.sqrt() / 4.0)).abs() < 1e-3, "{tilted:?}");
        // Never fewer than the camera draws.
        let drawn = StrandLod { target: 0.9, layers: 10.0 };
        assert_eq!(choose_for_volume(&settings(&[]), &cube(), Some(&drawn), 2.0, view, light).target, 0.9);
        // Still hair is built once from every strand; without LOD, every strand too.
        assert_eq!(choose_for_volume(&settings(&["animate=off"]), &cube(), None, 2.0, view, light).target, ALL_STRANDS);
        assert_eq!(choose_for_volume(&settings(&["strand_lod=off"]), &cube(), None, 2.0, view, light).target, ALL_STRANDS);
    }

    #[test]
    fn far_hair_draws_fewer_more_opaque_strands_that_stop_the_same_light() {
        let near = lod(5.0, &[]);
        assert!(near.target >= 1.0, "{near:?}");
        assert_eq!(near.alpha(0.5, 1.0), 0.5);
        let far = lod(200.0, &[]);
        assert!(far.target < 0.5 && far.target >= MIN_RATIO, "{far:?}");
        // Pixel widths: a pixel's world size grows with distance, and with it the layers.
        assert!((far.layers / lod(100.0, &[]).layers - 2.0).abs() < 1e-3);
        // Where the hair is as deep as its mean (factor 1) a share `target` of the n layers
        // is kept, and they stop what all of them would: (1 - α')^(n r) = (1 - α)^n.
        let n = far.layers;
        let kept = (1.0 - far.alpha(0.5, 1.0)).powf(n * far.target);
        assert!((kept - 0.5f32.powf(n)).abs() < 1e-4, "{kept}");
        // Where it is twice as deep, half as many are kept, each more opaque still; where
        // it is far thinner than the mean, every strand, at the hair's own alpha.
        assert!(far.target / 2.0 > MIN_RATIO);
        let dense = far.alpha(0.5, 2.0);
        assert!((((1.0 - dense).powf(2.0 * n * far.target / 2.0)) - 0.5f32.powf(2.0 * n)).abs() < 1e-4);
        assert_eq!(far.alpha(0.5, far.target / 2.0), 0.5);
        assert_eq!(lod(200.0, &["strand_lod=off"]).target, ALL_STRANDS);
    }

    #[test]
    fn a_partly_covered_pixel_passes_what_the_strands_it_stands_for_would() {
        // A quarter of the strands kept: each of their fragments, whatever its coverage c,
        // passes as much as the four strands it stands for, (1 − α c)^4.
        let quarter = StrandLod { target: 0.25, layers: 100.0 };
        for c in [0.1f32, 0.5, 0.9, 1.0] {
            let kept = quarter.opacity(0.5 * c, 1.0);
            assert!(((1.0 - kept) - (1.0 - 0.5 * c).powi(4)).abs() < 1e-5, "coverage {c}: {kept}");
            // Raising the alpha and covering after lets more through where c < 1.
            if c < 1.0 {
                assert!(1.0 - quarter.alpha(0.5, 1.0) * c > 1.0 - kept + 0.01, "coverage {c}");
            }
        }
        assert_eq!(StrandLod::ALL.opacity(0.3, 1.0), 0.3);
    }

    #[test]
    fn the_target_falls_smoothly_with_distance() {
        // The share kept where the hair is as deep as its mean (and at twice that depth).
        let shares = |d: f32| {
            let t = lod(d, &[]).target;
            [t.min(1.0), (t / 2.0).clamp(MIN_RATIO, 1.0)]
        };
        let mut last = shares(1.0);
        for step in 1..400 {
            let now = shares(1.0 + step as f32);
            for (n, l) in now.iter().zip(&last) {
                assert!(n <= l, "the share rose at {step}");
                assert!(l - n < 0.05, "a jump of {} at {step}", l - n);
            }
            last = now;
        }
    }
}
