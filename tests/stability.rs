//! Every method at its limits: extreme step counts and volume sizes, degenerate segments,
//! tiny and huge coordinates far from the origin. Each renders without a validation error and
//! gives the image the ordinary case gives (within a stated bound), or is refused up front.

mod common;

use common::*;
use glam::Vec3;
use vkhr::hair::HairStyle;
use vkhr::settings::RenderSettings;

fn settings(assignments: &[&str]) -> RenderSettings {
    let mut s = RenderSettings::default();
    for a in assignments {
        s.apply(a).unwrap_or_else(|e| panic!("{a}: {e}"));
    }
    s
}

/// A 10 x 10 patch of wavy strands around the origin (each strand 6 segments).
fn patch() -> HairStyle {
    let mut style = patch_style(Vec3::new(0.0, 2.0, 0.0), 10, 0.2, 4.0, 6, Vec3::new(0.6, 0.4, 0.25));
    for (i, p) in style.points.iter_mut().enumerate() {
        p.x += 0.15 * (i as f32 * 0.7).sin();
    }
    style
}

fn transformed(style: &HairStyle, scale: f32, offset: Vec3) -> HairStyle {
    let mut s = style.clone();
    for p in &mut s.points {
        *p = *p * scale + offset;
    }
    s.thickness = Some(vec![vkhr::hair::DEFAULT_THICKNESS * scale; s.points.len()]);
    s
}

fn flip(a: &Rendered, b: &Rendered) -> f32 {
    vkhr::metrics::mean_flip(&a.pixels, &b.pixels, a.width, a.height)
}

#[test]
fn raymarch_steps_from_one_to_4096_render_and_converge() {
    let style = patch();
    let frames = render_many(
        &style,
        &[
            settings(&["renderer=raymarch", "raymarch_steps=1"]),
            settings(&["renderer=raymarch", "raymarch_steps=1024"]),
            settings(&["renderer=raymarch", "raymarch_steps=2048"]),
            settings(&["renderer=raymarch", "raymarch_steps=4096"]),
        ],
        80,
        60,
        None,
    );
    let bg = background_u8(&RenderSettings::default());
    for (f, steps) in frames.iter().zip([1, 1024, 2048, 4096]) {
        assert!(f.count_not(bg) > 100, "{steps} steps: only {} hair pixels", f.count_not(bg));
    }
    // Per unit of length: above the automatic count, doubling the steps changes little.
    let (a, b) = (flip(&frames[1], &frames[2]), flip(&frames[2], &frames[3]));
    eprintln!("FLIP 1024 vs 2048 steps {a:.4}, 2048 vs 4096 {b:.4}");
    assert!(a < 0.01 && b < 0.01, "steps do not converge: {a} {b}");
}

#[test]
fn the_smallest_volume_renders_and_larger_ones_converge() {
    let style = patch();
    let frames = render_many(
        &style,
        &[
            settings(&["renderer=raymarch", "volume_resolution=4"]),
            settings(&["renderer=raymarch", "volume_resolution=64"]),
            settings(&["renderer=raymarch", "volume_resolution=128"]),
        ],
        80,
        60,
        None,
    );
    let bg = background_u8(&RenderSettings::default());
    assert!(frames[0].count_not(bg) > 100, "a 4-voxel volume lost the hair");
    let near = flip(&frames[1], &frames[2]);
    let coarse = flip(&frames[0], &frames[2]);
    eprintln!("FLIP 64 vs 128 voxels {near:.4}, 4 vs 128 {coarse:.4}");
    // Finer grids approach each other: no rise with resolution.
    assert!(near < coarse, "64 vs 128 ({near}) is not closer than 4 vs 128 ({coarse})");
}

fn colors_last(style: &HairStyle) -> Vec3 {
    *style.colors.as_ref().unwrap().last().unwrap()
}

#[test]
fn zero_length_and_duplicated_segments_change_nothing_visible() {
    let base = patch();
    // Every strand doubled (same points) and one extra strand of zero length.
    let mut degenerate = base.clone();
    degenerate.points.extend(base.points.clone());
    degenerate.strand_segments.extend(base.strand_segments.clone());
    degenerate.points.extend([Vec3::new(0.3, 0.5, 0.1); 3]);
    degenerate.strand_segments.push(2);
    let colors = base.colors.clone().unwrap();
    let mut all = colors.clone();
    all.extend(colors);
    all.extend([colors_last(&base); 3]);
    degenerate.colors = Some(all);
    for renderer in ["raster", "raymarch"] {
        let s = settings(&[&format!("renderer={renderer}"), "hair_alpha=0.5"]);
        let a = render(&base, &s, 80, 60);
        let b = render(&degenerate, &s, 80, 60);
        let bg = background_u8(&s);
        assert!(b.count_not(bg) >= a.count_not(bg), "{renderer}: degenerate segments removed hair");
        // Doubling every strand doubles its opacity: a different but close image, not garbage.
        let e = flip(&a, &b);
        eprintln!("{renderer}: FLIP with doubled and zero-length strands {e:.4}");
        assert!(e < 0.2, "{renderer}: {e}");
    }
}

#[test]
fn tiny_huge_and_far_off_coordinates_give_the_same_image() {
    let base = patch();
    for renderer in ["raster", "raymarch"] {
        let s = settings(&[&format!("renderer={renderer}"), "width_mode=pixels"]);
        let reference = render(&base, &s, 80, 60);
        // Far off: 1e7 from the origin at a scale the input's f32 points can still hold
        // (their spacing is 1 there).
        for (scale, offset) in [(1e-6, Vec3::ZERO), (1e6, Vec3::ZERO), (1e3, Vec3::new(1e7, -1e7, 1e7))] {
            let moved = render(&transformed(&base, scale, offset), &s, 80, 60);
            let e = flip(&reference, &moved);
            eprintln!("{renderer}: scale {scale:e}, offset {offset}: FLIP {e:.4}");
            assert!(e < 0.02, "{renderer}: scale {scale:e}, offset {offset}: FLIP {e} against the unit patch");
        }
    }
}

#[test]
fn the_camera_inside_the_hair_and_a_hair_of_a_few_pixels_render() {
    let style = patch();
    for renderer in ["raster", "raymarch", "hybrid"] {
        let s = settings(&[&format!("renderer={renderer}")]);
        let inside = render_many(&style, std::slice::from_ref(&s), 64, 48, Some(0.05)).pop().unwrap();
        let bg = background_u8(&s);
        assert!(inside.count_not(bg) > 0, "{renderer}: nothing seen from inside the hair");
        // About 3 pixels across: the hair still shows, on every path.
        let far = render_many(&style, std::slice::from_ref(&s), 64, 48, Some(20.0)).pop().unwrap();
        eprintln!("{renderer}: {} hair pixels at 20 radii", far.count_not(bg));
        assert!((1..=40).contains(&far.count_not(bg)), "{renderer}: a hair 20 radii away covers {} pixels", far.count_not(bg));
    }
}
