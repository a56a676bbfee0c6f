//! Segment level of detail, the other half of `strand_lod`: far away a strand's segments
//! shrink to a pixel or two on screen, and the compute rasterizer paid about as much for each
//! segment (its vertex's shadow and AO, its setup) as for the pixels it covers. Where they are
//! that short, it draws `segments_per_chord` consecutive segments of a strand as one chord,
//! from the first one's start to the last one's end, shaded from the chord's two ends.
//!
//! A chord of k segments of length s, with the strand bending by θ at each joint, departs from
//! them by about k² s θ / 8: the sagitta of the arc they follow. Per style and copy, k is the
//! largest (at most `MAX_SEGMENTS_PER_CHORD`) for which that departure stays within
//! `TOLERANCE_PIXELS`, for the style's median s θ at the copy's nearest point. The chord also
//! stays within `MAX_CHORD_PIXELS` on screen, because shadow and AO are evaluated only at its
//! ends. A strand's last segment is always drawn on its own: the tip fade ends there, and a
//! chord through it would spread the fade over every segment of the chord.

use super::camera::Camera;
use crate::hair::prepare::PreparedHair;
use glam::Vec3;

/// How far a chord may depart from the segments it stands for, in pixels: a quarter pixel.
/// Even sub-pixel departures register in FLIP (the band's coverage and its one fragment per
/// column move with the line). Measured against half a pixel (README "Measured: segment level
/// of detail"): the ponytail at 8 radii draws chords of 2 instead of 3, FLIP inside the hair
/// 0.0847 against 0.0886 (every strand 0.0768: issue 12's bound of +0.01 met, not missed), its
/// frame about 9% slower.
pub const TOLERANCE_PIXELS: f32 = 0.25;

/// The longest chord on screen, in pixels.
pub const MAX_CHORD_PIXELS: f32 = 8.0;

/// The most segments one chord stands for.
pub const MAX_SEGMENTS_PER_CHORD: u32 = 4;

/// What a style's strands look like per segment: what the chord length is chosen from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentShape {
    /// Mean length of a drawn segment (world units).
    pub length: f32,
    /// The median over the strands' joints of the mean length of the two segments that meet
    /// there times the angle between them (radians). A chord of 2 departs from its middle
    /// point by about half of this.
    pub bend: f32,
}

impl SegmentShape {
    /// No segments: nothing to merge.
    pub const NONE: SegmentShape = SegmentShape { length: 0.0, bend: 0.0 };

    pub fn of(hair: &PreparedHair) -> SegmentShape {
        let point = |i: u32| {
            let p = hair.positions[i as usize];
            Vec3::new(p[0], p[1], p[2])
        };
        let segments = hair.indices.len() / 2;
        if segments == 0 {
            return SegmentShape::NONE;
        }
        let total: f64 = hair.indices.chunks_exact(2).map(|s| (point(s[1]) - point(s[0])).length() as f64).sum();
        // Joints: a segment that starts where the previous one ended (the next strand's first
        // segment does not).
        let mut bends: Vec<f32> = hair
            .indices
            .chunks_exact(2)
            .zip(hair.indices.chunks_exact(2).skip(1))
            .filter(|(s, next)| s[1] == next[0])
            .map(|(s, next)| {
                let (a, b) = (point(s[1]) - point(s[0]), point(next[1]) - point(next[0]));
                let angle = a.normalize_or_zero().dot(b.normalize_or_zero()).clamp(-1.0, 1.0).acos();
                0.5 * (a.length() + b.length()) * angle
            })
            .collect();
        let bend = if bends.is_empty() {
            0.0
        } else {
            let middle = bends.len() / 2;
            *bends.select_nth_unstable_by(middle, f32::total_cmp).1
        };
        SegmentShape { length: (total / segments as f64) as f32, bend }
    }

    /// Segments per chord where a world unit spans `pixels_per_unit` pixels on screen.
    pub fn segments_per_chord(&self, pixels_per_unit: f32) -> u32 {
        let (length, bend) = (self.length * pixels_per_unit, self.bend * pixels_per_unit);
        if !(length.is_finite() && bend.is_finite()) || length <= 0.0 {
            return 1;
        }
        (2..=MAX_SEGMENTS_PER_CHORD)
            .take_while(|&k| {
                let k = k as f32;
                k * k * bend / 8.0 <= TOLERANCE_PIXELS && k * length <= MAX_CHORD_PIXELS
            })
            .last()
            .unwrap_or(1)
    }
}

/// Segments per chord for a copy whose nearest point is `point`: 1 (every segment) unless
/// `enabled` (`strand_lod` and `segment_lod`).
pub fn choose(enabled: bool, shape: &SegmentShape, camera: &Camera, height: u32, point: Vec3) -> u32 {
    if !enabled {
        return 1;
    }
    let depth = (point - camera.eye).dot((camera.target - camera.eye).normalize_or(Vec3::NEG_Z));
    shape.segments_per_chord(super::renderer::projected_pixels(camera, height, 1.0, depth))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hair::HairStyle;

    /// One strand of `segments` segments of length `s` along a circle, turning by `angle` at
    /// each joint.
    fn arc(segments: usize, s: f32, angle: f32) -> PreparedHair {
        let mut style = HairStyle::plain("arc", Vec::new(), Vec::new());
        style.strand_segments.push(segments as u32);
        let (mut p, mut heading) = (Vec3::ZERO, 0.0f32);
        style.points.push(p);
        for _ in 0..segments {
            p += s * Vec3::new(heading.cos(), heading.sin(), 0.0);
            style.points.push(p);
            heading += angle;
        }
        crate::hair::prepare::prepare(&style)
    }

    /// The largest distance of the points of `k` consecutive segments from the chord over
    /// them, for every chord start along the strand, in world units.
    fn departure(hair: &PreparedHair, k: usize) -> f32 {
        let p: Vec<Vec3> = hair.positions.iter().map(|p| Vec3::new(p[0], p[1], p[2])).collect();
        let mut worst = 0.0f32;
        for start in 0..p.len().saturating_sub(k) {
            let (a, b) = (p[start], p[start + k]);
            let dir = (b - a).normalize();
            for q in &p[start + 1..start + k] {
                let d = *q - a;
                worst = worst.max((d - dir * d.dot(dir)).length());
            }
        }
        worst
    }

    #[test]
    fn the_shape_is_the_segments_length_and_their_bend() {
        let shape = SegmentShape::of(&arc(20, 0.5, 0.1));
        assert!((shape.length - 0.5).abs() < 1e-4, "{shape:?}");
        assert!((shape.bend - 0.05).abs() < 1e-4, "{shape:?}");
        let straight = SegmentShape::of(&arc(20, 0.5, 0.0));
        assert!(straight.bend < 1e-3, "{straight:?}");
    }

    #[test]
    fn a_chord_departs_from_its_segments_by_no_more_than_the_tolerance() {
        for angle in [0.02f32, 0.1, 0.3] {
            let hair = arc(40, 1.0, angle);
            let shape = SegmentShape::of(&hair);
            for pixels_per_unit in [0.5f32, 1.0, 2.0, 4.0] {
                let k = shape.segments_per_chord(pixels_per_unit);
                // The exact departure of the chosen chords, on screen.
                let chosen = departure(&hair, k as usize) * pixels_per_unit;
                assert!(chosen <= TOLERANCE_PIXELS * 1.05, "angle {angle}, {pixels_per_unit} px: {k} segments depart {chosen} px");
                assert!(k as f32 * pixels_per_unit <= MAX_CHORD_PIXELS, "{k} segments of {pixels_per_unit} px");
                // One more would depart too far or reach too long (or is past the cap).
                if k < MAX_SEGMENTS_PER_CHORD {
                    let next = departure(&hair, k as usize + 1) * pixels_per_unit;
                    let longer = (k + 1) as f32 * pixels_per_unit;
                    assert!(next > TOLERANCE_PIXELS * 0.9 || longer > MAX_CHORD_PIXELS, "angle {angle}, {pixels_per_unit} px: {} segments would depart only {next} px", k + 1);
                }
            }
        }
    }

    #[test]
    fn short_straight_segments_merge_up_to_the_cap_and_long_ones_not_at_all() {
        let shape = SegmentShape { length: 1.0, bend: 0.0 };
        assert_eq!(shape.segments_per_chord(1.0), MAX_SEGMENTS_PER_CHORD);
        assert_eq!(shape.segments_per_chord(3.0), 2, "3 px segments: 2 make 6 px, 3 would make 9");
        assert_eq!(shape.segments_per_chord(5.0), 1);
        assert_eq!(SegmentShape::NONE.segments_per_chord(1.0), 1);
        assert_eq!(shape.segments_per_chord(f32::INFINITY), 1);
    }
}
