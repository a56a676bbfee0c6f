//! A deterministic shuffle of a style's strands, done once at load: afterwards any prefix of
//! the strands is a random subset of the style, so `strand_ratio` (and the strand level of
//! detail) can draw "the first r·N strands" and get an even thinning. Every per-point array
//! moves with its strand; the same file always gives the same order.

use super::rng::Rng;
use super::HairStyle;

/// `style` with its strands in a random order fixed by `seed` (Fisher–Yates).
pub fn shuffle_strands(style: &HairStyle, seed: u64) -> HairStyle {
    let n = style.strand_segments.len();
    let mut order: Vec<usize> = (0..n).collect();
    let mut rng = Rng::new(seed);
    for i in (1..n).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        order.swap(i, j);
    }
    reorder_strands(style, &order)
}

/// `style` with strand `order[i]` in place `i`; every per-point array moves with its strand.
pub fn reorder_strands(style: &HairStyle, order: &[usize]) -> HairStyle {
    let offsets = style.strand_offsets();
    let gather = |values: &[_]| -> Vec<_> { order.iter().flat_map(|&s| values[offsets[s]..offsets[s + 1]].iter().copied()).collect() };
    HairStyle {
        strand_segments: order.iter().map(|&s| style.strand_segments[s]).collect(),
        points: gather_points(&style.points, order, &offsets),
        thickness: style.thickness.as_ref().map(|t| gather(t)),
        transparency: style.transparency.as_ref().map(|t| gather(t)),
        colors: style.colors.as_ref().map(|c| gather_points(c, order, &offsets)),
        ..style.clone()
    }
}

/// The first round(ratio · N) strands (at least one), as `prepare::strand_prefix` counts
/// them: after the shuffle, a random subset of the style (a scene entry's `strand_ratio`).
pub fn keep_strand_prefix(style: &HairStyle, ratio: f32) -> HairStyle {
    let n = style.strand_segments.len();
    if n == 0 || ratio >= 1.0 {
        return style.clone();
    }
    let strands = ((ratio.clamp(0.0, 1.0) as f64 * n as f64).round() as usize).clamp(1, n);
    let points = style.strand_offsets()[strands];
    HairStyle {
        strand_segments: style.strand_segments[..strands].to_vec(),
        points: style.points[..points].to_vec(),
        thickness: style.thickness.as_ref().map(|t| t[..points].to_vec()),
        transparency: style.transparency.as_ref().map(|t| t[..points].to_vec()),
        colors: style.colors.as_ref().map(|c| c[..points].to_vec()),
        ..style.clone()
    }
}

fn gather_points(values: &[glam::Vec3], order: &[usize], offsets: &[usize]) -> Vec<glam::Vec3> {
    order.iter().flat_map(|&s| values[offsets[s]..offsets[s + 1]].iter().copied()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn style(strands: u32) -> HairStyle {
        // Strand s has s % 3 + 1 segments, its points at x = s, its colour and thickness = s.
        let mut strand_segments = Vec::new();
        let (mut points, mut colors, mut thickness) = (Vec::new(), Vec::new(), Vec::new());
        for s in 0..strands {
            let segments = s % 3 + 1;
            strand_segments.push(segments);
            for k in 0..=segments {
                points.push(Vec3::new(s as f32, k as f32, 0.0));
                colors.push(Vec3::splat(s as f32 / strands as f32));
                thickness.push(s as f32);
            }
        }
        HairStyle {
            name: "t".into(),
            strand_segments,
            points,
            thickness: Some(thickness),
            transparency: None,
            colors: Some(colors),
            default_thickness: 1.0,
            default_transparency: 0.0,
            default_color: Vec3::ONE,
            info: String::new(),
            shading: Default::default(),
        }
    }

    #[test]
    fn a_permutation_that_keeps_every_strand_whole() {
        let original = style(200);
        let shuffled = shuffle_strands(&original, 7);
        assert_eq!(shuffled.points.len(), original.points.len());
        let offsets = shuffled.strand_offsets();
        let mut seen = [false; 200];
        for (i, &segments) in shuffled.strand_segments.iter().enumerate() {
            let points = &shuffled.points[offsets[i]..offsets[i + 1]];
            let s = points[0].x as usize;
            assert!(!seen[s], "strand {s} twice");
            seen[s] = true;
            assert_eq!(segments, s as u32 % 3 + 1, "the segment count moved with the strand");
            for (k, p) in points.iter().enumerate() {
                assert_eq!(*p, Vec3::new(s as f32, k as f32, 0.0));
            }
            assert!(shuffled.thickness.as_ref().unwrap()[offsets[i]..offsets[i + 1]].iter().all(|&t| t == s as f32));
        }
        assert!(seen.iter().all(|&s| s));
        // Not the identity, and the same for the same seed.
        assert_ne!(shuffled.strand_segments, original.strand_segments);
        assert_eq!(shuffle_strands(&original, 7), shuffled);
        assert_ne!(shuffle_strands(&original, 8), shuffled);
    }

    #[test]
    fn a_prefix_is_an_even_subset() {
        // The first quarter of the shuffled strands covers the original index range evenly.
        let shuffled = shuffle_strands(&style(4000), 1);
        let offsets = shuffled.strand_offsets();
        let mut halves = [0i32; 2];
        for i in 0..1000 {
            halves[(shuffled.points[offsets[i]].x >= 2000.0) as usize] += 1;
        }
        assert!((halves[0] - 500).abs() < 80, "{halves:?}");
    }
}
