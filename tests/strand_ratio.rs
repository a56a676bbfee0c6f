//! `strand_ratio`: a frame draws (and voxelizes) exactly the first round(r·N) strands, and the
//! load-time shuffle makes those an even subset of the style.

mod common;

use common::*;
use glam::Vec3;
use vkhr::settings::RenderSettings;

fn settings(assignments: &[&str]) -> RenderSettings {
    let mut s = RenderSettings::default();
    for a in assignments {
        s.apply(a).unwrap_or_else(|e| panic!("{e}"));
    }
    s
}

#[test]
fn a_ratio_draws_exactly_the_first_strands() {
    let full = patch_style(Vec3::new(0.0, 3.0, 0.0), 10, 0.5, 6.0, 4, Vec3::new(0.6, 0.4, 0.2));
    // The first 30 of 100 strands, as a style of its own (same bounds: keep the corners).
    let mut first = full.clone();
    let points_per_strand = 5;
    first.strand_segments.truncate(30);
    first.points.truncate(30 * points_per_strand);
    first.colors.as_mut().unwrap().truncate(30 * points_per_strand);
    let base = ["shadows=none", "ambient_occlusion=off", "camera_yaw=0", "camera_pitch=0"];
    let mut with_ratio: Vec<&str> = base.to_vec();
    with_ratio.push("strand_ratio=0.3");
    let camera_from = |s: &RenderSettings| {
        let (center, radius) = vkhr::render::framing_sphere(&vkhr::hair::prepare::prepare(&full), s);
        vkhr::render::camera::Camera::framing(center, radius, Some(3.0), s, 1.0)
    };
    let s_ratio = settings(&with_ratio);
    let s_base = settings(&base);
    let content_full = vkhr::render::SceneContent::single(vkhr::hair::prepare::prepare(&full), Default::default());
    let content_first = vkhr::render::SceneContent::single(vkhr::hair::prepare::prepare(&first), Default::default());
    let camera = camera_from(&s_base);
    let a = render_scene(&content_full, std::slice::from_ref(&s_ratio), &camera, 96, 96).pop().unwrap();
    let b = render_scene(&content_first, std::slice::from_ref(&s_base), &camera, 96, 96).pop().unwrap();
    let all = render_scene(&content_full, std::slice::from_ref(&s_base), &camera, 96, 96).pop().unwrap();
    assert!(b.output.hair_pixels > 100, "the subset draws something");
    let differing = a.pixels.chunks_exact(4).zip(b.pixels.chunks_exact(4)).filter(|(p, q)| p != q).count();
    assert_eq!(differing, 0, "ratio 0.3 must draw exactly the first 30 strands: {differing} pixels differ ({} and {} hair pixels)", a.output.hair_pixels, b.output.hair_pixels);
    assert!(all.output.hair_pixels > a.output.hair_pixels, "the full set covers more");
}

#[test]
fn after_the_load_time_shuffle_a_ratio_thins_the_style_evenly() {
    // A patch written row after row (its first quarter of strands is one edge), loaded the way
    // the program loads files (which shuffles): a quarter of the strands keeps the outline
    // (the silhouette's bounding box) and covers fewer pixels.
    let patch = patch_style(Vec3::new(0.0, 3.0, 0.0), 24, 0.4, 6.0, 3, Vec3::new(0.6, 0.4, 0.2));
    let dir = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("ratio-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("patch.hair");
    vkhr::hair::yuksel::write_file(&patch, &path).unwrap();
    let content = vkhr::input::load_input(path.to_str().unwrap()).unwrap().prepare();
    let base = ["shadows=none", "ambient_occlusion=off", "camera_yaw=0", "camera_pitch=0"];
    let s_full = settings(&base);
    let mut quarter: Vec<&str> = base.to_vec();
    quarter.push("strand_ratio=0.25");
    let s_quarter = settings(&quarter);
    let (center, radius) = content.framing_sphere(&s_full);
    let camera = vkhr::render::camera::Camera::framing(center, radius, Some(3.0), &s_full, 1.0);
    let images = render_scene(&content, &[s_full.clone(), s_quarter], &camera, 96, 96);
    let bbox = |r: &Rendered| {
        let bg = background_u8(&s_full);
        let (mut lo, mut hi) = ((u32::MAX, u32::MAX), (0, 0));
        for y in 0..r.height {
            for x in 0..r.width {
                if r.pixel(x, y)[..3] != bg {
                    lo = (lo.0.min(x), lo.1.min(y));
                    hi = (hi.0.max(x), hi.1.max(y));
                }
            }
        }
        (lo, hi)
    };
    let (full, thin) = (bbox(&images[0]), bbox(&images[1]));
    for (a, b) in [(full.0 .0, thin.0 .0), (full.0 .1, thin.0 .1), (full.1 .0, thin.1 .0), (full.1 .1, thin.1 .1)] {
        assert!((a as i32 - b as i32).abs() <= 3, "a quarter of the strands moved the outline: {full:?} against {thin:?}");
    }
    assert!(images[1].output.hair_pixels < images[0].output.hair_pixels, "a quarter of the strands covers less");
    let _ = std::fs::remove_dir_all(&dir);
}
