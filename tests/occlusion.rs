//! Occlusion culling (`occlusion_culling`): the compute rasterizer drops the fragments that
//! dense hair in front hides, and the image stays the unculled one's (every fragment linked,
//! sorted and blended); hair too thin to hide anything runs no culling at all.

mod common;

use common::*;
use glam::Vec3;
use vkhr::hair::HairStyle;
use vkhr::settings::RenderSettings;

const SIZE: (u32, u32) = (320, 180);
const RED: Vec3 = Vec3::new(0.9, 0.05, 0.05);

fn settings(assignments: &[&str]) -> RenderSettings {
    let mut s = RenderSettings::default();
    // Seen from +z, level: the dense block lies between the camera and the red strands.
    for a in ["camera_yaw=0", "camera_pitch=0", "strand_lod=off"].iter().chain(assignments) {
        s.apply(a).unwrap_or_else(|e| panic!("{a}: {e}"));
    }
    s
}

/// A dense pale block of 80x80 strands (z from 0.2 to 0.6, x within ±0.2: hundreds of layers
/// per pixel) in front of a sparse red block twice as wide (z from -0.89 to -0.11), whose
/// sides show past the pale one.
fn block_before_red() -> HairStyle {
    let mut front = patch_style(Vec3::new(0.0, 0.5, 0.4), 80, 0.005, 1.0, 4, Vec3::splat(0.8));
    let back = patch_style(Vec3::new(0.0, 0.5, -0.5), 40, 0.02, 1.0, 4, RED);
    front.strand_segments.extend(back.strand_segments);
    front.points.extend(back.points);
    front.colors.as_mut().unwrap().extend(back.colors.unwrap());
    front
}

fn is_red(p: &[u8]) -> bool {
    let [r, g, b] = [p[0], p[1], p[2]].map(u32::from);
    r > 60 && r > 3 * g.max(1) && r > 3 * b.max(1)
}

fn ran_occlusion(r: &Rendered) -> bool {
    r.output.passes.iter().any(|(name, _)| *name == "occlusion")
}

#[test]
fn dense_hair_culls_what_it_hides_and_keeps_the_image() {
    let style = block_before_red();
    let r = render_many(&style, &[settings(&["occlusion_culling=off"]), settings(&["occlusion_culling=on"])], SIZE.0, SIZE.1, None);
    let (off, on) = (&r[0], &r[1]);
    assert!(!ran_occlusion(off) && ran_occlusion(on), "passes: {:?} / {:?}", off.output.passes, on.output.passes);
    let fragments = |r: &Rendered| r.output.ppll.as_ref().unwrap().fragments;
    let (all, kept) = (fragments(off), fragments(on));
    // The red block's fragments behind the pale one are hidden, and the pale block's own far
    // side: 41% of the fragments are culled (the rings of rays around a pixel keep a voxel's
    // margin at the pale block's edges).
    // In linear light: what the culled fragments could add is a share of the light, and near
    // black one 8-bit sRGB step is a few thousandths of it.
    let lin = |v: u8| vkhr::shading::srgb_to_linear(v as f32 / 255.0);
    let max_step = off.pixels.iter().zip(&on.pixels).map(|(a, b)| (lin(*a) - lin(*b)).abs()).fold(0.0, f32::max);
    let red = |r: &Rendered| r.pixels.chunks_exact(4).filter(|p| is_red(p)).count();
    let flip = vkhr::metrics::mean_flip(&off.pixels, &on.pixels, SIZE.0, SIZE.1);
    eprintln!("fragments {all} -> {kept}; largest change in linear light {max_step:.5}, mean 8-bit {:.4}; FLIP {flip:.5}; red pixels {} / {}", mae(&off.pixels, &on.pixels), red(off), red(on));
    assert!(kept * 10 < all * 7, "culling kept {kept} of {all} fragments");
    assert!(max_step <= 1.0 / 255.0, "a pixel changed by {max_step} in linear light");
    assert!(mae(&off.pixels, &on.pixels) < 0.05, "the image changed by {} on average", mae(&off.pixels, &on.pixels));
    assert!(flip < 0.002, "FLIP against the unculled frame {flip}");
    // The red block's sides still show, pixel for pixel.
    assert!(red(off) > 200, "the red strands do not show past the pale block: {}", red(off));
    assert_eq!(red(on), red(off));
}

#[test]
fn thin_hair_runs_no_culling_and_draws_every_fragment() {
    // 6x6 strands a tenth apart: well under one layer per pixel.
    let style = patch_style(Vec3::new(0.0, 0.5, 0.0), 6, 0.1, 1.0, 4, RED);
    let r = render_many(&style, &[settings(&["occlusion_culling=off"]), settings(&["occlusion_culling=on"])], SIZE.0, SIZE.1, None);
    assert!(!ran_occlusion(&r[1]), "passes: {:?}", r[1].output.passes);
    assert_eq!(r[0].output.ppll.as_ref().unwrap().fragments, r[1].output.ppll.as_ref().unwrap().fragments);
    assert!(r[0].pixels == r[1].pixels, "the same frame differs");
}

#[test]
fn a_still_frame_keeps_the_occlusion_depth_and_a_new_view_marches_its_own() {
    let style = block_before_red();
    let still = settings(&["occlusion_culling=on"]);
    let orbit = settings(&["occlusion_culling=on", "camera_yaw=25"]);
    let f = render_many(&style, &[still.clone(), still.clone(), orbit.clone(), orbit.clone(), still], SIZE.0, SIZE.1, None);
    let marched: Vec<bool> = f.iter().map(ran_occlusion).collect();
    assert_eq!(marched, [true, false, true, false, true], "frames that marched the occlusion depth");
    let fragments = |r: &Rendered| r.output.ppll.as_ref().unwrap().fragments;
    // A kept map still culls, exactly as the march it keeps: the same fragments, the same image.
    assert_eq!(fragments(&f[1]), fragments(&f[0]), "the kept map culled otherwise");
    assert_eq!(f[1].pixels, f[0].pixels);
    assert_eq!(fragments(&f[3]), fragments(&f[2]));
    assert_eq!(f[3].pixels, f[2].pixels);
    assert_eq!(f[4].pixels, f[0].pixels, "back at the first view");
    // The orbit's map is its own, not the first view's: a fresh renderer culls the same.
    let fresh = render_many(&style, &[orbit], SIZE.0, SIZE.1, None);
    assert_ne!(fragments(&f[0]), fragments(&fresh[0]), "the orbit changed nothing the test can see");
    assert_eq!(fragments(&f[3]), fragments(&fresh[0]), "the orbit culled with a stale map");
    assert_eq!(f[3].pixels, fresh[0].pixels);
    // Moving hair is rebuilt, so marched, every frame.
    let moving = settings(&["occlusion_culling=on", "animate=on"]);
    let m = render_many(&style, &[moving.clone(), moving], SIZE.0, SIZE.1, None);
    assert!(m.iter().all(ran_occlusion), "moving hair kept its occlusion depth: {:?}", m.iter().map(ran_occlusion).collect::<Vec<_>>());
}
