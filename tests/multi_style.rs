//! Scenes of several hair styles: each style picks its own level of detail and keeps its own
//! material, all in one frame and one sorted list, and each renders as it would alone.

mod common;

use common::*;
use glam::Vec3;
use vkhr::hair::prepare::prepare;
use vkhr::render::camera::Camera;
use vkhr::render::{PreparedStyle, SceneContent};
use vkhr::settings::RenderSettings;

fn settings(assignments: &[&str]) -> RenderSettings {
    let mut s = RenderSettings::default();
    for a in assignments {
        s.apply(a).unwrap_or_else(|e| panic!("{e}"));
    }
    s
}

fn content(styles: &[(&vkhr::hair::HairStyle, Option<f32>)]) -> SceneContent {
    SceneContent {
        styles: styles.iter().map(|(s, width)| PreparedStyle { hair: prepare(s), hints: Default::default(), width: *width }).collect(),
        meshes: Vec::new(),
    }
}

fn camera(eye: Vec3, target: Vec3, aspect: f32) -> Camera {
    Camera { eye, target, up: Vec3::Y, fov_y: 45f32.to_radians(), aspect, near: 0.5, far: 400.0 }
}

/// Background pixels of an image (exact background colour).
fn is_background(r: &Rendered, x: u32, y: u32, bg: [u8; 3]) -> bool {
    r.pixel(x, y)[..3] == bg
}

#[test]
fn each_style_picks_its_own_level_and_renders_as_it_would_alone() {
    // A near patch on the left (about 1.3 of its radii away: strands) and a far one on the
    // right (about 14 radii: volume), with nothing that couples them (no shadows, no AO).
    let near = patch_style(Vec3::new(-3.0, 2.0, 0.0), 12, 0.25, 4.0, 4, Vec3::new(0.8, 0.5, 0.2));
    let far = patch_style(Vec3::new(12.0, 6.0, -40.0), 12, 0.25, 4.0, 4, Vec3::new(0.2, 0.4, 0.8));
    let s = settings(&["renderer=hybrid", "shadows=none", "ambient_occlusion=false", "lod_near=3", "lod_far=8"]);
    let (w, h) = (160, 120);
    let cam = camera(Vec3::new(0.0, 0.0, 5.0), Vec3::new(0.0, 0.0, -10.0), w as f32 / h as f32);
    let both = render_scene(&content(&[(&near, None), (&far, None)]), &[s.clone()], &cam, w, h).pop().unwrap();
    let lod = &both.output.lod;
    assert_eq!(lod.style_levels.len(), 2);
    assert_eq!(lod.style_levels[0], vec![0.0], "the near style is rasterized");
    assert_eq!(lod.style_levels[1], vec![1.0], "the far style is raymarched");
    assert_eq!((lod.raster_instances, lod.volume_instances), (1, 1));
    let names: Vec<&str> = both.output.passes.iter().map(|(n, _)| *n).collect();
    assert!(names.contains(&"strands") && names.contains(&"raymarch"), "{names:?}");
    // One timing per technique, however many styles it drew.
    assert_eq!(names.iter().filter(|n| **n == "voxelize").count(), 1, "{names:?}");

    let alone_near = render_scene(&content(&[(&near, None)]), &[s.clone()], &cam, w, h).pop().unwrap();
    let alone_far = render_scene(&content(&[(&far, None)]), &[s.clone()], &cam, w, h).pop().unwrap();
    assert_eq!(alone_near.output.lod.levels, vec![0.0]);
    assert_eq!(alone_far.output.lod.levels, vec![1.0]);
    let bg = background_u8(&s);
    let (mut near_pixels, mut far_pixels) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let (a, b) = (is_background(&alone_near, x, y, bg), is_background(&alone_far, x, y, bg));
            assert!(a || b, "the two patches overlap on screen at {x},{y}");
            // Where one style alone is background, the scene shows exactly the other alone.
            let expected = if a { alone_far.pixel(x, y) } else { alone_near.pixel(x, y) };
            assert_eq!(both.pixel(x, y), expected, "pixel {x},{y}");
            near_pixels += !a as u32;
            far_pixels += !b as u32;
        }
    }
    assert!(near_pixels > 500 && far_pixels > 20, "near {near_pixels}, far {far_pixels} pixels");
    assert_eq!(both.output.hair_pixels, alone_near.output.hair_pixels + alone_far.output.hair_pixels);
}

#[test]
fn a_style_keeps_its_own_strand_width() {
    // Two rows of eight vertical strands, far enough apart that wider lines cover more.
    let row = |x0: f32, c: Vec3| {
        let strands: Vec<_> = (0..8).map(|i| (Vec3::new(x0 + i as f32 * 0.6, 2.0, 0.0), Vec3::new(x0 + i as f32 * 0.6, -2.0, 0.0), c)).collect();
        segments_style(&strands)
    };
    let left = row(-4.6, Vec3::new(0.8, 0.5, 0.2));
    let right = row(0.4, Vec3::new(0.2, 0.4, 0.8));
    let s = settings(&["renderer=raster", "shadows=none", "ambient_occlusion=false", "strand_width=1"]);
    let (w, h) = (160, 120);
    let cam = camera(Vec3::new(0.0, 0.0, 12.0), Vec3::ZERO, w as f32 / h as f32);
    let plain = render_scene(&content(&[(&left, None), (&right, None)]), &[s.clone()], &cam, w, h).pop().unwrap();
    let wide = render_scene(&content(&[(&left, None), (&right, Some(4.0))]), &[s.clone()], &cam, w, h).pop().unwrap();
    let bg = background_u8(&s);
    let covered = |r: &Rendered, xs: std::ops::Range<u32>| {
        let mut n = 0;
        for y in 0..h {
            for x in xs.clone() {
                n += !is_background(r, x, y, bg) as u32;
            }
        }
        n
    };
    let half = w / 2;
    assert_eq!(covered(&plain, 0..half), covered(&wide, 0..half), "the left style changed with the right one's width");
    let (thin, thick) = (covered(&plain, half..w), covered(&wide, half..w));
    assert!(thick as f32 > 2.0 * thin as f32, "width 4 covers {thick} pixels, width 1 {thin}");
}

#[test]
fn the_pair_scene_renders_both_styles_from_the_command_line() {
    let json = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("pair-stats.json");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/pair.ron");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_vkhr"))
        .args([scene, "--headless", "--width", "96", "--height", "64", "--renderer", "raymarch", "--stats"])
        .arg(&json)
        .env("VKHR_VALIDATE", "1")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stats: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(stats["styles"], 2);
    assert_eq!(stats["strands"], 70_000);
    assert_eq!(stats["lod"]["style_levels"].as_array().unwrap().len(), 2);
    assert_eq!(stats["validation_errors"], 0);
    assert!(stats["hair_pixels"].as_u64().unwrap() > 100);
}
