//! Derives what the renderer uploads from a `HairStyle`: per-point positions with the
//! tip-faded thickness, unit tangents, packed colours, line-list indices and bounds.

use super::lod_order::{self, LodOrder};
use super::HairStyle;
use crate::shader_interface::STRAND_LOD_MIN_RATIO;
use glam::{DVec3, Vec3};

/// GPU-ready hair: one entry per point in every per-point vector.
#[derive(Clone, Debug, PartialEq)]
pub struct PreparedHair {
    /// xyz; w = thickness after tip fade.
    pub positions: Vec<[f32; 4]>,
    /// Unit tangent xyz; w = the strand's density factor (`lod_order.rs`; 1 in the shuffle's
    /// own order).
    pub tangents: Vec<[f32; 4]>,
    /// RGBA8 packed, r in the low byte: the colour as stored (sRGB-encoded 0..1 → 0..255
    /// rounded), alpha = 1 - transparency.
    pub colors: Vec<u32>,
    /// Line list, 2 per drawn segment (global point indices); zero-length segments are left
    /// out, so the strands and the volume (which voxelizes this list) see the same segments.
    pub indices: Vec<u32>,
    pub bounds_min: Vec3,
    pub bounds_max: Vec3,
    /// Centre of the AABB.
    pub center: Vec3,
    /// Max distance from `center` to any point (a bounding sphere); always > 0.
    pub radius: f32,
    pub strands: usize,
    /// Drawn segments: `indices.len() / 2`.
    pub segments: usize,
    /// Per strand, where it ends: (points before the next strand, indices before it). A
    /// prefix of the strands is a prefix of every array (`strand_ratio`).
    pub strand_ends: Vec<[u32; 2]>,
    /// The strand level of detail's keys and density factors, per strand in this order.
    pub lod: LodOrder,
}

/// The bounding radius of a degenerate style (one point, or all points equal), so that
/// camera framing never divides by zero.
const MIN_RADIUS: f32 = 1e-6;

/// Fallback tangent for a strand whose first differences all have zero length.
const FALLBACK_TANGENT: Vec3 = Vec3::Y;

/// What the renderer draws of `style`, as the viewer, `--headless` and the benchmark prepare
/// it: the strands shuffled by `seed` (a prefix is a random subset), the first `strand_ratio`
/// of them kept, then in the level of detail's order, moved by `offset`.
pub fn prepare_for_drawing(style: &HairStyle, seed: u64, strand_ratio: Option<f32>, offset: DVec3) -> PreparedHair {
    let mut shuffled = super::shuffle::shuffle_strands(style, seed);
    if let Some(ratio) = strand_ratio {
        shuffled = super::shuffle::keep_strand_prefix(&shuffled, ratio);
    }
    prepare_in_lod_order(&shuffled, offset)
}

/// `prepare_at` with the strands in the level of detail's order (`lod_order.rs`): sorted by
/// key, each strand's density factor in its tangents' w. `style` must be shuffled already.
pub fn prepare_in_lod_order(style: &HairStyle, offset: DVec3) -> PreparedHair {
    let (sorted, lod) = lod_order::order_by_density(style, STRAND_LOD_MIN_RATIO);
    let mut hair = prepare_at(&sorted, offset);
    let mut first = 0usize;
    for (end, &factor) in hair.strand_ends.iter().zip(&lod.factors) {
        for t in &mut hair.tangents[first..end[0] as usize] {
            t[3] = factor;
        }
        first = end[0] as usize;
    }
    hair.lod = lod;
    hair
}

/// Prepares `style` for drawing. The style must satisfy the `HairStyle` invariants (every
/// loader guarantees them; see `validate`), otherwise this may panic on a short array.
///
/// * Tangents: central differences inside a strand, forward at the root, backward at the
///   tip; a zero-length difference reuses the strand's previous tangent (or +Y).
/// * Thickness: the per-point array as is, or `default_thickness` with the strand's last
///   point set to 0 (the reference's tip fade).
/// * Bounds: the true min/max of the points (unlike the reference, the origin is not forced in).
/// * Indices: one line per segment, except zero-length ones (both points equal).
pub fn prepare(style: &HairStyle) -> PreparedHair {
    prepare_at(style, DVec3::ZERO)
}

/// `prepare` with every position moved by `offset`, added in `f64` (a style placed far from the
/// origin comes near it without losing precision). Tangents and zero-length segments are
/// judged on the style's own points.
pub fn prepare_at(style: &HairStyle, offset: DVec3) -> PreparedHair {
    let n = style.points.len();
    let segments = style.segments();
    let mut out = PreparedHair {
        positions: Vec::with_capacity(n),
        tangents: Vec::with_capacity(n),
        colors: Vec::with_capacity(n),
        indices: Vec::with_capacity(segments * 2),
        bounds_min: Vec3::splat(f32::INFINITY),
        bounds_max: Vec3::splat(f32::NEG_INFINITY),
        center: Vec3::ZERO,
        radius: MIN_RADIUS,
        strands: style.strands(),
        segments,
        strand_ends: Vec::with_capacity(style.strands()),
        lod: lod_order::uniform(style.strands(), STRAND_LOD_MIN_RATIO),
    };
    let default_color = pack_color(style.default_color, 1.0 - style.default_transparency);
    let mut first = 0usize;
    for &strand_segments in &style.strand_segments {
        let count = strand_segments as usize + 1;
        let points = &style.points[first..first + count];
        let mut previous_tangent = None;
        for (k, &own) in points.iter().enumerate() {
            let global = first + k;
            let p = if offset == DVec3::ZERO { own } else { (own.as_dvec3() + offset).as_vec3() };
            let tangent = tangent_at(points, k)
                .or(previous_tangent)
                .unwrap_or(FALLBACK_TANGENT);
            previous_tangent = Some(tangent);
            let thickness = match &style.thickness {
                Some(t) => t[global],
                None if k + 1 == count => 0.0, // tip fade
                None => style.default_thickness,
            };
            out.positions.push([p.x, p.y, p.z, thickness]);
            out.tangents.push([tangent.x, tangent.y, tangent.z, 1.0]);
            out.colors.push(point_color(style, global, default_color));
            if k > 0 && points[k - 1] != own {
                out.indices.push(global as u32 - 1);
                out.indices.push(global as u32);
            }
            out.bounds_min = out.bounds_min.min(p);
            out.bounds_max = out.bounds_max.max(p);
        }
        first += count;
        out.strand_ends.push([first as u32, out.indices.len() as u32]);
    }
    if n == 0 {
        out.bounds_min = Vec3::ZERO;
        out.bounds_max = Vec3::ZERO;
    }
    out.segments = out.indices.len() / 2;
    out.center = (out.bounds_min + out.bounds_max) * 0.5;
    // The sphere needs the centre, hence this second (cheap, read-only) pass.
    let max_sq = out
        .positions
        .iter()
        .map(|p| Vec3::new(p[0], p[1], p[2]).distance_squared(out.center))
        .fold(0.0f32, f32::max);
    out.radius = max_sq.sqrt().max(MIN_RADIUS);
    out
}

/// The normalised difference at point `k`, or `None` where it has zero length.
fn tangent_at(points: &[Vec3], k: usize) -> Option<Vec3> {
    let last = points.len() - 1;
    let difference = match k {
        _ if last == 0 => return None,
        0 => points[1] - points[0],
        _ if k == last => points[k] - points[k - 1],
        _ => points[k + 1] - points[k - 1],
    };
    difference.try_normalize()
}

fn point_color(style: &HairStyle, i: usize, default: u32) -> u32 {
    match (&style.colors, &style.transparency) {
        (None, None) => default,
        (colors, transparency) => {
            let rgb = colors.as_ref().map_or(style.default_color, |c| c[i]);
            let t = transparency
                .as_ref()
                .map_or(style.default_transparency, |t| t[i]);
            pack_color(rgb, 1.0 - t)
        }
    }
}

/// 0..1 → 0..255 rounded (clamped), with r in the low byte.
pub fn pack_color(rgb: Vec3, alpha: f32) -> u32 {
    let byte = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u32;
    byte(rgb.x) | byte(rgb.y) << 8 | byte(rgb.z) << 16 | byte(alpha) << 24
}

/// The first round(ratio · N) of the N strands whose ends are `strand_ends` (at least one
/// when there is any): (strands, points, indices) they take. Rounded, not ceiled: an f32
/// ratio of 0.3 is 0.30000001, and 100 strands at 0.3 are 30.
pub fn strand_prefix(strand_ends: &[[u32; 2]], ratio: f32) -> (u32, u32, u32) {
    let n = strand_ends.len();
    if n == 0 {
        return (0, 0, 0);
    }
    let strands = ((ratio.clamp(0.0, 1.0) as f64 * n as f64).round() as usize).clamp(1, n);
    let [points, indices] = strand_ends[strands - 1];
    (strands as u32, points, indices)
}

/// The strands the level of detail draws at target ratio `target` (`lod_order.rs`: those whose
/// keys are below it) within the first `ratio` of them (at least one when there is any), as
/// `strand_prefix` returns them.
pub fn lod_prefix(strand_ends: &[[u32; 2]], keys: &[f32], ratio: f32, target: f32) -> (u32, u32, u32) {
    let by_ratio = strand_prefix(strand_ends, ratio);
    let kept = keys.partition_point(|&k| k < target) as u32;
    if kept >= by_ratio.0 {
        return by_ratio;
    }
    let strands = kept.max(1);
    let [points, indices] = strand_ends[strands as usize - 1];
    (strands, points, indices)
}

impl PreparedHair {
    /// Bytes the per-point and index buffers take on the GPU.
    pub fn gpu_bytes(&self) -> usize {
        use std::mem::size_of_val;
        size_of_val(self.positions.as_slice())
            + size_of_val(self.tangents.as_slice())
            + size_of_val(self.colors.as_slice())
            + size_of_val(self.indices.as_slice())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hair::ShadingHints;

    fn style(strand_segments: Vec<u32>, points: Vec<Vec3>) -> HairStyle {
        HairStyle {
            name: "t".into(),
            strand_segments,
            points,
            thickness: None,
            transparency: None,
            colors: None,
            default_thickness: 0.5,
            default_transparency: 0.25,
            default_color: Vec3::new(1.0, 0.5, 0.0),
            info: String::new(),
            shading: ShadingHints::default(),
        }
    }

    fn v(x: f32, y: f32, z: f32) -> Vec3 {
        Vec3::new(x, y, z)
    }

    #[test]
    fn tangents_thickness_indices_and_bounds() {
        let s = style(
            vec![2, 1],
            vec![
                v(0., 0., 0.),
                v(1., 0., 0.),
                v(1., 2., 0.),
                v(5., 5., 5.),
                v(5., 5., 7.),
            ],
        );
        let p = prepare(&s);
        assert_eq!(p.strands, 2);
        assert_eq!(p.segments, 3);
        assert_eq!(p.indices, vec![0, 1, 1, 2, 3, 4]);
        assert_eq!(p.tangents[0], [1.0, 0.0, 0.0, 1.0]); // forward at the root
        let c = v(1., 2., 0.).normalize(); // central: p2 - p0
        assert_eq!(p.tangents[1], [c.x, c.y, c.z, 1.0]);
        assert_eq!(p.tangents[2], [0.0, 1.0, 0.0, 1.0]); // backward at the tip
        assert_eq!(p.tangents[4], [0.0, 0.0, 1.0, 1.0]);
        let w: Vec<f32> = p.positions.iter().map(|q| q[3]).collect();
        assert_eq!(w, vec![0.5, 0.5, 0.0, 0.5, 0.0]);
        assert_eq!(p.bounds_min, v(0., 0., 0.));
        assert_eq!(p.bounds_max, v(5., 5., 7.));
        assert_eq!(p.center, v(2.5, 2.5, 3.5));
        assert!((p.radius - v(2.5, 2.5, 3.5).length()).abs() < 1e-6);
        // 1.0, 0.5, 0.0 with alpha 0.75 → 255, 128, 0, 191.
        assert_eq!(p.colors[0], 255 | 128 << 8 | 191 << 24);
        assert_eq!(p.gpu_bytes(), 5 * 36 + 6 * 4);
    }

    #[test]
    fn bounds_do_not_include_the_origin() {
        let s = style(vec![1], vec![v(10., 11., 12.), v(11., 13., 12.)]);
        let p = prepare(&s);
        assert_eq!(p.bounds_min, v(10., 11., 12.));
        assert_eq!(p.bounds_max, v(11., 13., 12.));
    }

    #[test]
    fn degenerate_strands_reuse_tangents() {
        // Root and second point coincide: no previous tangent, so +Y; then a real segment,
        // then a repeated tip that reuses the previous tangent.
        let s = style(
            vec![3],
            vec![v(0., 0., 0.), v(0., 0., 0.), v(0., 0., 3.), v(0., 0., 3.)],
        );
        let p = prepare(&s);
        // Only the real segment is drawn.
        assert_eq!(p.indices, vec![1, 2]);
        assert_eq!(p.segments, 1);
        assert_eq!(crate::hair::zero_length_segments(&s), 2);
        assert_eq!(p.tangents[0], [0.0, 1.0, 0.0, 1.0]);
        assert_eq!(p.tangents[1], [0.0, 0.0, 1.0, 1.0]);
        assert_eq!(p.tangents[2], [0.0, 0.0, 1.0, 1.0]);
        assert_eq!(p.tangents[3], [0.0, 0.0, 1.0, 1.0]);
        let single = prepare(&style(vec![0], vec![v(1., 1., 1.)]));
        assert_eq!(single.tangents[0], [0.0, 1.0, 0.0, 1.0]);
        assert!(single.indices.is_empty());
        assert!(single.radius > 0.0);
    }

    #[test]
    fn an_offset_moves_positions_in_double_precision() {
        // The offset is added in f64, then the sum rounded to f32.
        let s = style(vec![1], vec![v(0.0, 0.0, 0.0), v(0.5, 0.25, 0.0)]);
        let near = prepare_at(&s, DVec3::new(-1e7 - 0.25, 0.0, 0.0) + DVec3::new(1e7, -0.125, 0.0));
        assert_eq!(near.positions[1][..3], [0.25, 0.125, 0.0]);
        let p = prepare_at(&s, DVec3::new(-0.25, -0.125, 0.0));
        assert_eq!(p.positions[0][..3], [-0.25, -0.125, 0.0]);
        assert_eq!(p.positions[1][..3], [0.25, 0.125, 0.0]);
        assert_eq!(p.center, Vec3::ZERO);
        assert_eq!(p.radius, v(0.25, 0.125, 0.0).length());
        assert_eq!(p.tangents, prepare(&s).tangents);
        assert_eq!(p.indices, prepare(&s).indices);
    }

    #[test]
    fn per_point_arrays_win_over_defaults() {
        let mut s = style(vec![1], vec![v(0., 0., 0.), v(0., 1., 0.)]);
        s.thickness = Some(vec![0.3, 0.2]);
        s.transparency = Some(vec![0.0, 1.0]);
        s.colors = Some(vec![v(0., 0., 1.), v(2., -1., 0.5)]);
        let p = prepare(&s);
        assert_eq!(p.positions[1][3], 0.2); // a given thickness is not faded
        assert_eq!(p.colors[0], 255 << 16 | 255 << 24);
        assert_eq!(p.colors[1], 255 | 128 << 16);
        s.colors = None;
        assert_eq!(prepare(&s).colors[1], 255 | 128 << 8);
    }

    #[test]
    fn the_lod_prefix_is_the_keys_below_the_target_within_the_ratio() {
        let ends = [[2, 2], [4, 4], [6, 6], [8, 8]];
        let keys = [0.0, 0.1, 0.2, 0.5];
        assert_eq!(lod_prefix(&ends, &keys, 1.0, 0.15), (2, 4, 4));
        assert_eq!(lod_prefix(&ends, &keys, 1.0, f32::INFINITY), (4, 8, 8));
        // Within the ratio's first strand; never none.
        assert_eq!(lod_prefix(&ends, &keys, 0.25, 0.3), (1, 2, 2));
        assert_eq!(lod_prefix(&ends, &keys, 1.0, -1.0), (1, 2, 2));
        assert_eq!(lod_prefix(&[], &[], 1.0, 0.5), (0, 0, 0));
    }
}
