//! Hybrid level of detail: pure strands near, pure volume far, a monotonic cross-fade in
//! between, and a crowd whose instances pick their own levels in one frame.

mod common;

use common::*;
use vkhr::hair;
use vkhr::settings::RenderSettings;

fn settings(assignments: &[&str]) -> RenderSettings {
    let mut s = RenderSettings::default();
    for a in assignments {
        s.apply(a).unwrap_or_else(|e| panic!("{e}"));
    }
    s
}

fn ran(r: &Rendered, pass: &str) -> bool {
    r.output.passes.iter().any(|(name, _)| *name == pass)
}

#[test]
fn hybrid_is_raster_near_raymarch_far_and_fades_monotonically_between() {
    let (style, _) = hair::load("builtin:curly").unwrap();
    let common = ["shadows=volume"];
    let raster = settings(&[&common[..], &["renderer=raster"]].concat());
    let march = settings(&[&common[..], &["renderer=raymarch"]].concat());
    let hybrid = settings(&[&common[..], &["renderer=hybrid", "lod_near=2", "lod_far=8"]].concat());
    let (w, h) = (160, 120);
    // Near: 1.5 radii is below lod_near (2 here): pure strands, the very same image as raster.
    let near = render_many(&style, &[raster.clone(), hybrid.clone()], w, h, Some(1.5));
    assert!(near[0].pixels == near[1].pixels, "near, hybrid differs from raster");
    assert!(!ran(&near[1], "raymarch") && ran(&near[1], "strands"));
    // Far: beyond lod_far (8): pure volume, the same image as the raymarcher.
    let far = render_many(&style, &[march.clone(), hybrid.clone()], w, h, Some(9.0));
    assert!(far[0].pixels == far[1].pixels, "far, hybrid differs from raymarch");
    assert!(ran(&far[1], "raymarch") && !ran(&far[1], "strands") && !ran(&far[1], "shadow_map"));
    // In between, the image moves from one to the other as the camera backs off.
    let distances = [2.0, 3.5, 5.0, 6.5, 8.0];
    let mut to_raster = Vec::new();
    let mut to_march = Vec::new();
    for d in distances {
        let r = render_many(&style, &[raster.clone(), march.clone(), hybrid.clone()], w, h, Some(d));
        to_raster.push(mae(&r[2].pixels, &r[0].pixels));
        to_march.push(mae(&r[2].pixels, &r[1].pixels));
        let level = r[2].output.lod.levels[0];
        assert!((0.0..=1.0).contains(&level));
    }
    eprintln!("hybrid vs raster {to_raster:?}\nhybrid vs raymarch {to_march:?}");
    // Compare each image's distance to the two ends relative to their gap: the fraction
    // of the way from raster to raymarch must not go back.
    let fraction: Vec<f64> = to_raster.iter().zip(&to_march).map(|(a, b)| a / (a + b).max(1e-9)).collect();
    assert!(fraction[0] < 0.05 && fraction[4] > 0.95, "ends: {fraction:?}");
    for pair in fraction.windows(2) {
        assert!(pair[1] >= pair[0] - 0.02, "not monotonic: {fraction:?}");
    }
}

#[test]
fn coverage_mode_switches_at_the_same_size_on_screen() {
    let (style, _) = hair::load("builtin:curly").unwrap();
    // A narrower field of view at the same distance makes the hair bigger on screen:
    // in coverage mode that lowers the level, in distance mode it does not.
    let wide = settings(&["renderer=hybrid", "lod_mode=coverage", "fov=45"]);
    let narrow = settings(&["renderer=hybrid", "lod_mode=coverage", "fov=20"]);
    let narrow_distance = settings(&["renderer=hybrid", "lod_mode=distance", "fov=20"]);
    // 11 radii lies in the default blend (lod_near 8, lod_far 16).
    let r = render_many(&style, &[wide, narrow, narrow_distance], 96, 64, Some(11.0));
    let levels: Vec<f32> = r.iter().map(|x| x.output.lod.levels[0]).collect();
    assert!(levels[1] < levels[0], "coverage mode ignored the size on screen: {levels:?}");
    assert!((levels[2] - levels[0]).abs() < 1e-6, "distance mode depends on the field of view: {levels:?}");
}

#[test]
fn a_crowd_mixes_both_paths_in_one_frame() {
    let (style, _) = hair::load("builtin:curly").unwrap();
    // Nine copies on a grid, the camera close to the front ones: near copies rasterize, far
    // ones raymarch.
    let s = settings(&["renderer=hybrid", "instances=9", "camera_yaw=0", "camera_pitch=20", "lod_near=3", "lod_far=4"]);
    let r = render_many(&style, &[s], 200, 120, Some(1.1)).pop().unwrap();
    let lod = &r.output.lod;
    assert_eq!(lod.levels.len(), 9);
    assert!(lod.levels.contains(&0.0) && lod.levels.contains(&1.0), "{lod:?}");
    assert!(ran(&r, "strands") && ran(&r, "raymarch"));
    assert!(r.output.hair_pixels > 0);
}

#[test]
fn the_dithered_transition_picks_one_path_per_pixel() {
    let (style, _) = hair::load("builtin:curly").unwrap();
    let blend = settings(&["renderer=hybrid"]);
    let dither = settings(&["renderer=hybrid", "lod_dither=on"]);
    // In the default blend (lod_near 8, lod_far 16): a level of about 0.32.
    let r = render_many(&style, &[blend, dither], 160, 120, Some(11.0));
    assert!(r[0].output.lod.levels[0] > 0.1 && r[0].output.lod.levels[0] < 0.9);
    assert!(r[0].pixels != r[1].pixels, "dithering changed nothing");
    assert!(r[1].output.hair_pixels > 0);
}
