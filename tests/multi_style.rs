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
        ..Default::default()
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
    let both = render_scene(&content(&[(&near, None), (&far, None)]), std::slice::from_ref(&s), &cam, w, h).pop().unwrap();
    let lod = &both.output.lod;
    assert_eq!(lod.style_levels.len(), 2);
    assert_eq!(lod.style_levels[0], vec![0.0], "the near style is rasterized");
    assert_eq!(lod.style_levels[1], vec![1.0], "the far style is raymarched");
    assert_eq!((lod.raster_instances, lod.volume_instances), (1, 1));
    let names: Vec<&str> = both.output.passes.iter().map(|(n, _)| *n).collect();
    assert!(names.contains(&"strands") && names.contains(&"raymarch"), "{names:?}");
    // One timing per technique, however many styles it drew.
    assert_eq!(names.iter().filter(|n| **n == "voxelize").count(), 1, "{names:?}");

    let alone_near = render_scene(&content(&[(&near, None)]), std::slice::from_ref(&s), &cam, w, h).pop().unwrap();
    let alone_far = render_scene(&content(&[(&far, None)]), std::slice::from_ref(&s), &cam, w, h).pop().unwrap();
    assert_eq!(alone_near.output.lod.levels, vec![0.0]);
    assert_eq!(alone_far.output.lod.levels, vec![1.0]);
    let bg = background_u8(&s);
    let (mut near_pixels, mut far_pixels) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let (a, b) = (is_background(&alone_near, x, y, bg), is_background(&alone_far, x, y, bg));
            assert!(a || b, "the two patches overlap on screen at {x},{y}");
            // Where one style alone is background, the scene shows exactly the other alone.
            // The far style alone has nothing to sort and blends straight into the colour
            // target (16 bits per channel), where the scene sorts it through the linked list
            // (8 bits): one step apart at most.
            let (expected, slack) = if a { (alone_far.pixel(x, y), 1) } else { (alone_near.pixel(x, y), 0) };
            let got = both.pixel(x, y);
            assert!((0..4).all(|c| got[c].abs_diff(expected[c]) <= slack), "pixel {x},{y}: {got:?} vs {expected:?}");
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
    let plain = render_scene(&content(&[(&left, None), (&right, None)]), std::slice::from_ref(&s), &cam, w, h).pop().unwrap();
    let wide = render_scene(&content(&[(&left, None), (&right, Some(4.0))]), std::slice::from_ref(&s), &cam, w, h).pop().unwrap();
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

#[test]
fn a_lone_raymarched_copy_skips_the_linked_list_and_looks_as_through_it() {
    let hair = patch_style(Vec3::ZERO, 24, 0.04, 1.0, 4, Vec3::new(0.6, 0.45, 0.3));
    // A second style behind the camera: nothing of it shows, but two raymarched copies make
    // the frame sort through the linked list.
    let hidden = patch_style(Vec3::new(0.0, 0.0, 40.0), 4, 0.04, 1.0, 4, Vec3::ONE);
    let s = settings(&["renderer=raymarch"]);
    let (w, h) = (160, 120);
    let cam = camera(Vec3::new(0.3, 0.2, 2.5), Vec3::new(0.0, -0.5, 0.0), w as f32 / h as f32);
    let direct = render_scene(&content(&[(&hair, None)]), std::slice::from_ref(&s), &cam, w, h).pop().unwrap();
    let listed = render_scene(&content(&[(&hair, None), (&hidden, None)]), std::slice::from_ref(&s), &cam, w, h).pop().unwrap();
    let names = |r: &Rendered| r.output.passes.iter().map(|(n, _)| *n).collect::<Vec<_>>();
    assert!(!names(&direct).contains(&"ppll_clear") && !names(&direct).contains(&"ppll_resolve"), "{:?}", names(&direct));
    assert!(direct.output.ppll.is_none());
    assert!(names(&listed).contains(&"ppll_resolve") && listed.output.ppll.is_some());
    // The same rays: the list stores colour in 8 bits per channel, the direct blend in 16.
    let bg = background_u8(&s);
    let hair_pixels = direct.pixels.chunks_exact(4).filter(|p| p[..3] != bg).count();
    assert!(hair_pixels > 2000, "{hair_pixels}");
    let diffs: Vec<u8> = direct.pixels.iter().zip(&listed.pixels).map(|(a, b)| a.abs_diff(*b)).collect();
    let mean = diffs.iter().map(|&d| d as f64).sum::<f64>() / diffs.len() as f64;
    let max = diffs.iter().copied().max().unwrap_or(0);
    eprintln!("direct vs listed: {hair_pixels} hair pixels, mean difference {mean:.3}, max {max}");
    assert!(mean < 0.2 && max <= 2, "direct vs listed: mean {mean:.3}, max {max}");
    let (rays, listed_rays) = (direct.output.volume.unwrap().rays, listed.output.volume.unwrap().rays);
    assert!(rays > 0 && rays == listed_rays, "rays {rays} vs {listed_rays}");
}
