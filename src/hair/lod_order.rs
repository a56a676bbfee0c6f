//! The strand level of detail's order, fixed once at load after the shuffle: strands sorted
//! so that every prefix thins dense hair more than sparse hair (a ponytail's tips, a
//! fringe's edge), and with each strand its local density, which the shaders turn into that
//! strand's own opacity.
//!
//! A strand's density factor `f` is how many layers a pixel over it holds relative to the
//! hair's mean over covered pixels, measured on a coarse grid along x, y and z (projected
//! strand length per column, relative to the mean over covered columns) and averaged over
//! the three views, so it does not depend on the camera. With the frame's target ratio `R`
//! (the kept layers over the mean layers) a strand keeps with probability
//! `r = clamp(R / f, MIN, 1)`: where the hair is `f` times as deep, `1 / f` as many strands
//! are kept, so every part keeps about the target layers, and a thin part far below the mean
//! keeps all of its strands. With `u` the strand's place in the shuffle (uniform in (0, 1)),
//! it is drawn when `u < r`, that is when its key `u · f` (0 below `MIN`) is below `R`: the
//! drawn strands are the prefix of the key order whose keys are below `R`, and as the camera
//! recedes (R falls) they leave one at a time.
//!
//! The factor also weighs how deep a strand lies below the hair's surface (`keep_factors`):
//! what a view shows of dense hair is its outer layers, and a subset that thins them changes
//! which strands lie in front, which is what FLIP against every strand's image sees. So `f`
//! is the density factor times `(SURFACE_BIAS + D) / mean(SURFACE_BIAS + D)`, `D` the strand's
//! mean depth in layers (relative to the mean column) from the nearer side of each column it
//! lies in, along x, y and z: outer strands keep longer, inner ones leave first, with the
//! camera's target `R` unchanged.

use super::HairStyle;
use glam::Vec3;

/// Cells along the longest side of the grid the densities are measured on (as the crossing
/// estimate's occupancy grid, so that "covered" means the same to both).
const GRID_CELLS: f32 = 32.0;

/// How much a strand's depth below the surface weighs in its factor: `(SURFACE_BIAS + D)`,
/// `D` in mean layers. Measured at 1280x720 (FLIP inside the hair against the references,
/// `lod_layers` 32; README "Measured: strand level of detail"): 0.5 brought the ponytail at 8
/// radii from 0.0986 to 0.0857 (every strand 0.0778) for 7% more fragments; 0.1 gave 0.0851
/// for 14% more, 1.0 gave 0.0892.
pub const SURFACE_BIAS: f64 = 0.5;

/// Per strand of a style in its LOD order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LodOrder {
    /// The strands' factors `f` (> 0): density times the surface weight (`keep_factors`).
    pub factors: Vec<f32>,
    /// Their keys, ascending: the prefix drawn at target ratio `R` is the keys below `R`.
    pub keys: Vec<f32>,
}

/// The uniform order (every factor 1): a prefix is the shuffle's.
pub fn uniform(strands: usize, min_ratio: f32) -> LodOrder {
    let keys = (0..strands).map(|i| key(place(i, strands), 1.0, min_ratio)).collect();
    LodOrder { factors: vec![1.0; strands], keys }
}

/// `style` (already shuffled) with its strands sorted by key, and their order.
pub fn order_by_density(style: &HairStyle, min_ratio: f32) -> (HairStyle, LodOrder) {
    let n = style.strand_segments.len();
    let factors = keep_factors(style);
    let keys: Vec<f32> = (0..n).map(|i| key(place(i, n), factors[i], min_ratio)).collect();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| keys[a].total_cmp(&keys[b]));
    let sorted = super::shuffle::reorder_strands(style, &order);
    let lod = LodOrder { factors: order.iter().map(|&s| factors[s]).collect(), keys: order.iter().map(|&s| keys[s]).collect() };
    (sorted, lod)
}

impl LodOrder {
    /// Strands drawn at target ratio `target` (`f32::INFINITY`: all).
    pub fn drawn(&self, target: f32) -> usize {
        self.keys.partition_point(|&k| k < target)
    }
}

/// Strand `i` of `n`'s place in the shuffle, in (0, 1).
fn place(i: usize, n: usize) -> f32 {
    ((i as f64 + 0.5) / n as f64) as f32
}

fn key(place: f32, factor: f32, min_ratio: f32) -> f32 {
    if place < min_ratio {
        0.0
    } else {
        place * factor
    }
}

/// Per strand: its density factor (1 for a strand without length).
pub fn density_factors(style: &HairStyle) -> Vec<f32> {
    measure(style).into_iter().map(|(density, _)| density).collect()
}

/// Per strand: the factor its key and opacity follow, its density factor times its weight
/// for its depth below the surface (`SURFACE_BIAS`).
pub fn keep_factors(style: &HairStyle) -> Vec<f32> {
    let measured = measure(style);
    let n = measured.len().max(1) as f64;
    let mean = measured.iter().map(|&(_, depth)| SURFACE_BIAS + depth).sum::<f64>() / n;
    measured.iter().map(|&(density, depth)| (density as f64 * (SURFACE_BIAS + depth) / mean).max(1e-3) as f32).collect()
}

/// Per strand: its density factor, and its mean depth in layers below the surface (relative
/// to the mean column, from the nearer side of each column it lies in); 1 and 0 for a strand
/// without length.
fn measure(style: &HairStyle) -> Vec<(f32, f64)> {
    let n = style.strand_segments.len();
    let (lo, hi) = style.points.iter().fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    let extent = hi - lo;
    let longest = extent.max_element();
    if n == 0 || longest.is_nan() || longest <= 0.0 {
        return vec![(1.0, 0.0); n];
    }
    let cell = longest / GRID_CELLS;
    let dims = (extent / cell).ceil().as_uvec3().max(glam::UVec3::ONE);
    let cell_of = |p: Vec3| ((p - lo) / cell).floor().as_ivec3().clamp(glam::IVec3::ZERO, dims.as_ivec3() - 1).as_uvec3();
    // Columns along axis a are indexed by the other two cell coordinates.
    let column = |a: usize, c: glam::UVec3| -> usize {
        match a {
            0 => (c.y + dims.y * c.z) as usize,
            1 => (c.x + dims.x * c.z) as usize,
            _ => (c.x + dims.x * c.y) as usize,
        }
    };
    let sizes = [(dims.y * dims.z) as usize, (dims.x * dims.z) as usize, (dims.x * dims.y) as usize];
    let mut columns: [Vec<f64>; 3] = [vec![0.0; sizes[0]], vec![0.0; sizes[1]], vec![0.0; sizes[2]]];
    // Each segment in pieces under a cell long, each piece's length as the column along each
    // axis sees it (projected on the column's cross-section).
    let pieces = |visit: &mut dyn FnMut(usize, glam::UVec3, Vec3)| {
        let offsets = style.strand_offsets();
        for s in 0..n {
            for w in style.points[offsets[s]..offsets[s + 1]].windows(2) {
                let d = w[1] - w[0];
                let steps = (d.length() / cell).ceil().max(1.0) as u32;
                for k in 0..steps {
                    let mid = w[0] + d * ((k as f32 + 0.5) / steps as f32);
                    visit(s, cell_of(mid), d / steps as f32);
                }
            }
        }
    };
    // Per cell and axis: the length its column holds before it (towards the axis's low
    // side), plus half its own; a first pass sums each cell's own.
    let cells = (dims.x * dims.y * dims.z) as usize;
    let cell_index = |c: glam::UVec3| (c.x + dims.x * (c.y + dims.y * c.z)) as usize;
    let mut before: [Vec<f64>; 3] = [vec![0.0; cells], vec![0.0; cells], vec![0.0; cells]];
    pieces(&mut |_, c, d| {
        for (a, col) in columns.iter_mut().enumerate() {
            let l = projected(d, a) as f64;
            col[column(a, c)] += l;
            before[a][cell_index(c)] += l;
        }
    });
    for (a, slab) in before.iter_mut().enumerate() {
        let mut run = vec![0.0f64; sizes[a]];
        for k in 0..dims[a] {
            for z in 0..if a == 2 { 1 } else { dims.z } {
                for y in 0..if a == 1 { 1 } else { dims.y } {
                    for x in 0..if a == 0 { 1 } else { dims.x } {
                        let mut c = glam::UVec3::new(x, y, z);
                        c[a] = k;
                        let (i, col) = (cell_index(c), column(a, c));
                        let own = slab[i];
                        slab[i] = run[col] + 0.5 * own;
                        run[col] += own;
                    }
                }
            }
        }
    }
    let means: Vec<f64> = columns
        .iter()
        .map(|col| {
            let covered = col.iter().filter(|&&v| v > 0.0).count().max(1);
            col.iter().sum::<f64>() / covered as f64
        })
        .collect();
    // Per strand and axis: its pieces' columns relative to the mean, weighted by the length
    // that view sees.
    let mut sums = vec![[0.0f64; 3]; n];
    let mut lengths = vec![[0.0f64; 3]; n];
    let mut depths = vec![0.0f64; n];
    pieces(&mut |s, c, d| {
        for a in 0..3 {
            // No view of the whole hair sees length along an axis its strands all follow.
            if means[a] > 0.0 {
                let l = projected(d, a) as f64;
                let total = columns[a][column(a, c)];
                sums[s][a] += l * total / means[a];
                lengths[s][a] += l;
                let low = before[a][cell_index(c)];
                depths[s] += l * low.min(total - low).max(0.0) / means[a];
            }
        }
    });
    // The views weighted by the length each sees: one that sees the strand end on (a point)
    // hardly counts.
    (0..n)
        .map(|s| {
            let length: f64 = lengths[s].iter().sum();
            if length > 0.0 {
                (((sums[s].iter().sum::<f64>() / length) as f32).max(1e-3), depths[s] / length)
            } else {
                (1.0, 0.0)
            }
        })
        .collect()
}

/// The length of `d` seen along axis `a`.
fn projected(d: Vec3, a: usize) -> f32 {
    let along = d[a];
    (d.length_squared() - along * along).max(0.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An even spread over the unit square (the R2 sequence).
    fn r2(i: u32) -> (f32, f32) {
        ((0.5 + i as f64 * 0.754_877_666).fract() as f32, (0.5 + i as f64 * 0.569_840_291).fract() as f32)
    }

    /// Straight strands along y: `dense` in a 1×1 block at x in [0, 1), `sparse` spread over
    /// x in [3, 4), each one unit long, all at z in [0, 1).
    fn two_blocks(dense: u32, sparse: u32) -> HairStyle {
        let mut points = Vec::new();
        let mut place = |x: f32, z: f32| {
            points.push(Vec3::new(x, 0.0, z));
            points.push(Vec3::new(x, 1.0, z));
        };
        for i in 0..dense {
            place(r2(i).0, r2(i).1);
        }
        for i in 0..sparse {
            place(3.0 + r2(i).0, r2(i).1);
        }
        HairStyle::plain("t", vec![1; (dense + sparse) as usize], points)
    }

    #[test]
    fn dense_strands_get_larger_factors_in_proportion() {
        let style = two_blocks(900, 100);
        let f = density_factors(&style);
        let dense = f[..900].iter().sum::<f32>() / 900.0;
        let sparse = f[900..].iter().sum::<f32>() / 100.0;
        // Each view's covered columns average to 1. Along z the two blocks cover as many
        // columns, the dense one's holding 0.9 of the length (1.8), the sparse one's 0.1
        // (0.2); along x the blocks share their columns (both span the same y and z), so
        // every strand sees 1; along y the strands are seen end on (no length), so that view
        // has no weight: dense (1.8 + 1) / 2, sparse (0.2 + 1) / 2, each a little more as a
        // strand sits, on average, in columns fuller than the mean (the spread is not
        // perfectly even: measured 1.10 and 1.07 along x, 1.91 and 0.23 along z).
        assert!((dense - 1.5).abs() < 0.1, "{dense}");
        assert!((sparse - 0.65).abs() < 0.1, "{sparse}");
    }

    #[test]
    fn the_drawn_prefix_keeps_sparse_strands_longer() {
        let style = two_blocks(900, 100);
        let (sorted, lod) = order_by_density(&shuffled(&style), 1.0 / 64.0);
        assert!(lod.keys.windows(2).all(|k| k[0] <= k[1]));
        assert_eq!(sorted.strand_segments.len(), 1000);
        // At a target ratio of 0.2 a strand is kept with probability clamp(0.2 / f): about a
        // third of the sparse ones (f ≈ 0.6), a seventh of the dense ones (f ≈ 1.4).
        let drawn = lod.drawn(0.2);
        let sparse_kept = (0..drawn).filter(|&i| sorted.points[2 * i].x >= 3.0).count();
        let dense_kept = drawn - sparse_kept;
        let (sparse_share, dense_share) = (sparse_kept as f32 / 100.0, dense_kept as f32 / 900.0);
        assert!(dense_share > 0.1 && dense_share < 0.19, "{dense_kept} of 900 dense strands");
        assert!(sparse_share > 1.6 * dense_share, "{sparse_kept} of 100 sparse strands, {dense_kept} of 900 dense");
        // Everything at an infinite target, the MIN share at zero.
        assert_eq!(lod.drawn(f32::INFINITY), 1000);
        assert_eq!(lod.drawn(0.0), 0);
        assert_eq!(lod.drawn(1e-9), (1000.0f32 / 64.0).round() as usize);
        // The factors moved with their strands.
        let again = keep_factors(&sorted);
        for (a, b) in again.iter().zip(&lod.factors) {
            assert!((a - b).abs() < 1e-5);
        }
    }

    #[test]
    fn outer_strands_keep_longer_than_inner_ones_of_the_same_density() {
        // Straight strands along y filling a 4 × 1 × 4 block evenly: every strand is as dense
        // as the next, but those near the block's sides lie under fewer layers. Seen along x
        // a strand at x lies under min(x, 4 − x) / 4 of its column's mean layers, along z
        // likewise (along y it is seen end on): the core's depth is about 0.5, a ring half a
        // unit wide along the x sides about (0.25 + 1) / 8, the mean 0.25. With SURFACE_BIAS
        // 0.5 their weights are about 1.0 / 0.75 and 0.66 / 0.75.
        let mut points = Vec::new();
        let count = 4000;
        for i in 0..count {
            let (u, v) = r2(i);
            points.push(Vec3::new(4.0 * u, 0.0, 4.0 * v));
            points.push(Vec3::new(4.0 * u, 1.0, 4.0 * v));
        }
        let style = HairStyle::plain("block", vec![1; count as usize], points.clone());
        let (density, keep) = (density_factors(&style), keep_factors(&style));
        let mean = |f: &[f32], pick: &dyn Fn(Vec3) -> bool| {
            let chosen: Vec<f32> = (0..count as usize).filter(|&s| pick(points[2 * s])).map(|s| f[s]).collect();
            chosen.iter().sum::<f32>() / chosen.len() as f32
        };
        let core = |p: Vec3| (p.x - 2.0).abs() < 0.5 && (p.z - 2.0).abs() < 0.5;
        let ring = |p: Vec3| p.x < 0.5 || p.x > 3.5;
        // The density alone does not tell them apart.
        let (density_core, density_ring) = (mean(&density, &core), mean(&density, &ring));
        assert!((density_ring / density_core - 1.0).abs() < 0.1, "density {density_core} / {density_ring}");
        // The depth does: the ring keeps about 0.66 as long (measured 0.687).
        let ratio = mean(&keep, &ring) / mean(&keep, &core);
        eprintln!("keep factors, ring over core: {ratio:.3}; density factors {:.3}", density_ring / density_core);
        assert!((ratio - 0.66).abs() < 0.08, "ring over core {ratio}");
        // And the camera's target keeps as many strands in all: the weights average to 1.
        let all = |_: Vec3| true;
        assert!((mean(&keep, &all) / mean(&density, &all) - 1.0).abs() < 0.05);
    }

    #[test]
    fn the_uniform_order_is_the_shuffle() {
        let lod = uniform(100, 1.0 / 64.0);
        assert_eq!(lod.drawn(0.5), 50);
        assert_eq!(lod.drawn(f32::INFINITY), 100);
        assert!(lod.factors.iter().all(|&f| f == 1.0));
    }

    fn shuffled(style: &HairStyle) -> HairStyle {
        crate::hair::shuffle::shuffle_strands(style, 3)
    }
}
