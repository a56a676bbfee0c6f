//! How many strands a ray crosses per unit length inside a style's hair: what ADSM needs to
//! count the strands behind the first occluder (`shadow_density=auto`), derived from the
//! strands rather than tuned. A ray through fibres of length density L (length per volume)
//! and width w crosses L · w · sin θ of them per unit length, θ the angle between the ray and
//! the fibres; averaged over the style's tangents, sin θ ≈ sqrt(1 − lᵀ M l) with M the
//! length-weighted second moment of the tangents (the volume's `crossing_factor`).

use crate::hair::prepare::PreparedHair;
use glam::{Mat3, Vec3};

/// Cells along the longest side of the grid that measures the volume the hair fills: coarse
/// enough that a cell holds many strands (so the hair's volume is not its strands' own).
const OCCUPANCY_CELLS: f32 = 32.0;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StrandCrossings {
    /// Strand length per unit volume inside the hair, each segment weighted by its width
    /// relative to the style's widest and by its opacity.
    pub length_per_volume: f32,
    /// Second moment of the tangents, weighted as the length.
    pub moments: Mat3,
    /// Volume the hair fills (occupied cells of the coarse grid), and its projected area
    /// along x, y and z: volume / projected area is the hair's mean depth along a view.
    pub volume: f32,
    pub projected_areas: Vec3,
}

impl StrandCrossings {
    /// No strands: nothing is crossed.
    pub const NONE: StrandCrossings = StrandCrossings { length_per_volume: 0.0, moments: Mat3::ZERO, volume: 0.0, projected_areas: Vec3::ZERO };

    pub fn of(hair: &PreparedHair) -> StrandCrossings {
        let base = hair.positions.iter().map(|p| p[3]).fold(0.0f32, f32::max);
        let extent = hair.bounds_max - hair.bounds_min;
        let longest = extent.max_element();
        if hair.segments == 0 || longest <= 0.0 {
            return StrandCrossings::NONE;
        }
        let cell = longest / OCCUPANCY_CELLS;
        let dims = (extent / cell).ceil().as_uvec3().max(glam::UVec3::ONE);
        let mut occupied = vec![false; (dims.x * dims.y * dims.z) as usize];
        let mut mark = |p: Vec3| {
            let c = ((p - hair.bounds_min) / cell).floor().as_ivec3().clamp(glam::IVec3::ZERO, dims.as_ivec3() - 1).as_uvec3();
            occupied[(c.x + dims.x * (c.y + dims.y * c.z)) as usize] = true;
        };
        let (mut length, mut moments) = (0.0f64, [[0.0f64; 3]; 3]);
        for pair in hair.indices.chunks_exact(2) {
            let (a, b) = (hair.positions[pair[0] as usize], hair.positions[pair[1] as usize]);
            let (pa, pb) = (Vec3::new(a[0], a[1], a[2]), Vec3::new(b[0], b[1], b[2]));
            let d = pb - pa;
            let len = d.length();
            // Every cell the segment passes through, sampled at under a cell apart.
            let samples = (len / cell).ceil().max(1.0) as u32;
            for k in 0..=samples {
                mark(pa + d * (k as f32 / samples as f32));
            }
            if len <= 0.0 {
                continue;
            }
            let relative = if base > 0.0 { 0.5 * (a[3] + b[3]) / base } else { 1.0 };
            let opacity = 0.5 * (alpha(hair.colors[pair[0] as usize]) + alpha(hair.colors[pair[1] as usize]));
            let weight = (len * relative * opacity) as f64;
            length += weight;
            let t = d / len;
            for (i, row) in moments.iter_mut().enumerate() {
                for (j, m) in row.iter_mut().enumerate() {
                    *m += weight * (t[i] * t[j]) as f64;
                }
            }
        }
        let volume = occupied.iter().filter(|&&o| o).count() as f64 * (cell as f64).powi(3);
        if length <= 0.0 || volume <= 0.0 {
            return StrandCrossings::NONE;
        }
        // Cells seen along each axis: a column is covered if any cell in it is occupied.
        let at = |x: u32, y: u32, z: u32| occupied[(x + dims.x * (y + dims.y * z)) as usize];
        let columns = |a: u32, b: u32, c: u32, cell_of: &dyn Fn(u32, u32, u32) -> bool| (0..a).map(|i| (0..b).filter(|&j| (0..c).any(|k| cell_of(i, j, k))).count()).sum::<usize>();
        let area = |n: usize| n as f32 * cell * cell;
        let projected_areas = Vec3::new(
            area(columns(dims.y, dims.z, dims.x, &|y, z, x| at(x, y, z))),
            area(columns(dims.x, dims.z, dims.y, &|x, z, y| at(x, y, z))),
            area(columns(dims.x, dims.y, dims.z, &|x, y, z| at(x, y, z))),
        );
        let m = |i: usize, j: usize| (moments[i][j] / length) as f32;
        StrandCrossings {
            length_per_volume: (length / volume) as f32,
            moments: Mat3::from_cols(Vec3::new(m(0, 0), m(1, 0), m(2, 0)), Vec3::new(m(0, 1), m(1, 1), m(2, 1)), Vec3::new(m(0, 2), m(1, 2), m(2, 2))),
            volume: volume as f32,
            projected_areas,
        }
    }

    /// Strands `width` world units wide crossed per world unit along `direction` (unit).
    pub fn per_length(&self, direction: Vec3, width: f32) -> f32 {
        let along = direction.dot(self.moments * direction).clamp(0.0, 1.0);
        self.length_per_volume * width * (1.0 - along).sqrt()
    }
}

impl StrandCrossings {
    /// Mean strand layers a ray along `direction` (unit) meets through the hair, for strands
    /// `width` world units wide: crossings per length × the hair's mean depth along it
    /// (volume over projected area; the area of a box-like shape along a tilted axis is
    /// about the axis areas weighted by the direction's components).
    pub fn layers(&self, direction: Vec3, width: f32) -> f32 {
        let area = direction.abs().dot(self.projected_areas);
        if area <= 0.0 {
            return 0.0;
        }
        self.per_length(direction, width) * self.volume / area
    }
}

fn alpha(packed: u32) -> f32 {
    (packed >> 24) as f32 / 255.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hair::HairStyle;

    /// A slab of parallel straight strands along x, `n`×`n` of them `spacing` apart, opaque.
    fn slab(n: usize, spacing: f32, length: f32) -> PreparedHair {
        let mut style = HairStyle::plain("slab", Vec::new(), Vec::new());
        for i in 0..n {
            for j in 0..n {
                style.strand_segments.push(8);
                for k in 0..=8 {
                    style.points.push(Vec3::new(length * k as f32 / 8.0, i as f32 * spacing, j as f32 * spacing));
                }
            }
        }
        crate::hair::prepare::prepare(&style)
    }

    #[test]
    fn a_slab_of_parallel_strands_is_crossed_at_its_density() {
        // 40×40 strands 1 apart: one strand per unit area of cross-section, so a ray across
        // them meets width / spacing per unit length (less the tip fade's half-width last
        // segment: 15/16); along them it meets none.
        let hair = slab(40, 1.0, 40.0);
        let c = StrandCrossings::of(&hair);
        let across = c.per_length(Vec3::Y, 0.1);
        // The occupancy grid rounds the slab's volume up by up to a cell on each side.
        assert!((0.085..=0.101).contains(&across), "{across}");
        assert!(c.per_length(Vec3::X, 0.1) < 1e-3);
        let diagonal = c.per_length(Vec3::new(1.0, 1.0, 0.0).normalize(), 0.1);
        assert!((diagonal / across - std::f32::consts::FRAC_1_SQRT_2).abs() < 0.01, "{diagonal}");
    }

    #[test]
    fn a_view_across_the_slab_meets_its_strands_once_each() {
        // Looking along z through 40 rows of strands: 40 × width / spacing layers (less the
        // tip fade's 1/16); along x, the strands' own axis, none.
        let c = StrandCrossings::of(&slab(40, 1.0, 40.0));
        let layers = c.layers(Vec3::Z, 0.1);
        assert!((3.4..=4.0).contains(&layers), "{layers}");
        assert!(c.layers(Vec3::X, 0.1) < 0.05);
    }

    #[test]
    fn no_segments_cross_nothing() {
        let hair = slab(0, 1.0, 1.0);
        assert_eq!(StrandCrossings::of(&hair), StrandCrossings::NONE);
    }
}
