//! Strand level of detail: far hair draws a subset of its strands, reported per style; the
//! image stays close to the full set's, and a zoom changes it as smoothly as the full set's
//! (no popping).

mod common;

use common::*;
use glam::Vec3;
use vkhr::render::camera::Camera;
use vkhr::render::{Renderer, Submission};
use vkhr::settings::RenderSettings;

const SIZE: (u32, u32) = (160, 90);

fn settings(assignments: &[&str]) -> RenderSettings {
    let mut s = RenderSettings::default();
    for a in assignments {
        s.apply(a).unwrap_or_else(|e| panic!("{a}: {e}"));
    }
    s
}

/// Mean absolute difference of two RGBA8 sRGB images in linear light.
fn mean_linear_difference(a: &[u8], b: &[u8]) -> f64 {
    let lin = |v: u8| vkhr::shading::srgb_to_linear(v as f32 / 255.0) as f64;
    let sum: f64 = a.chunks_exact(4).zip(b.chunks_exact(4)).map(|(p, q)| (0..3).map(|c| (lin(p[c]) - lin(q[c])).abs()).sum::<f64>()).sum();
    sum / (a.len() / 4 * 3) as f64
}

/// `content` rendered with `base` from `distance` radii at w x h, every strand and then the
/// level of detail's subset.
fn every_strand_and_subset(ctx: &std::sync::Arc<vkhr::gpu::GpuContext>, content: &vkhr::render::content::SceneContent, base: &RenderSettings, distance: f32, (w, h): (u32, u32)) -> (vkhr::bench::measure::Measured, vkhr::bench::measure::Measured) {
    let camera = vkhr::bench::measure::camera(content, base, distance, w, h);
    let render = |lod: &str| {
        let mut s = base.clone();
        s.apply(lod).unwrap();
        vkhr::bench::measure::measure(ctx, content, &s, &camera, w, h, 0, 1).expect("render")
    };
    (render("strand_lod=off"), render("strand_lod=on"))
}

/// Frames along a zoom from `near` to `far` radii, with `s`, on one renderer; returns each
/// frame's pixels, its drawn strand ratio and its segments per chord.
fn zoom(s: &RenderSettings, near: f32, far: f32, frames: usize) -> Vec<(Vec<u8>, f32, u32)> {
    let (style, _) = vkhr::hair::load("builtin:straight").unwrap();
    let prepared = drawn(&style);
    let (w, h) = SIZE;
    let (center, radius) = vkhr::render::framing_sphere(&prepared, s);
    let at = |k: usize| near * (far / near).powf(k as f32 / (frames - 1) as f32);
    let camera = |d: f32| Camera::framing(center, radius, Some(d), s, w as f32 / h as f32);
    let ctx = context();
    let mut renderer = Renderer::new(ctx.clone(), &prepared, &style.shading, s, &camera(at(0)), w, h).expect("renderer");
    let mut out = Vec::new();
    for k in 0..frames {
        let frame = renderer.render(s, &camera(at(k)), Submission::Single, true).expect("frame");
        out.push((frame.pixels.unwrap(), frame.lod.strand_ratios[0], frame.lod.segments_per_chord[0]));
    }
    drop(renderer);
    assert_no_validation_errors(&ctx.validation);
    out
}

#[test]
fn far_hair_draws_a_subset_that_looks_like_the_whole() {
    let full = zoom(&settings(&["strand_lod=off"]), 2.0, 8.0, 2);
    let lod = zoom(&settings(&["strand_lod=on"]), 2.0, 8.0, 2);
    for (k, ((full, r_full, _), (lod, r_lod, _))) in full.iter().zip(&lod).enumerate() {
        assert_eq!(*r_full, 1.0);
        let flip = vkhr::metrics::mean_flip(full, lod, SIZE.0, SIZE.1);
        eprintln!("frame {k}: strands drawn {r_lod:.3}, FLIP against all strands {flip:.4}");
        assert!(*r_lod < 0.5, "dense hair at {SIZE:?} kept {r_lod} of its strands");
        assert!(flip < 0.03, "the subset differs from the whole by FLIP {flip}");
    }
    assert!(lod[1].1 < lod[0].1, "the farther view kept as many strands");
}

#[test]
fn a_zoom_changes_the_image_as_smoothly_as_with_every_strand() {
    // 16 frames from 3 to 4.5 radii: the LOD drops strands all along, and begins to draw
    // segments as chords.
    let frames = 16;
    let largest_step = |run: &[(Vec<u8>, f32, u32)]| run.windows(2).map(|w| mean_linear_difference(&w[0].0, &w[1].0)).fold(0.0, f64::max);
    let full = zoom(&settings(&["strand_lod=off"]), 3.0, 4.5, frames);
    let lod = zoom(&settings(&["strand_lod=on"]), 3.0, 4.5, frames);
    let (full_step, lod_step) = (largest_step(&full), largest_step(&lod));
    let ratios: Vec<f32> = lod.iter().map(|f| f.1).collect();
    let chords: Vec<u32> = lod.iter().map(|f| f.2).collect();
    eprintln!("largest frame-to-frame change: all strands {full_step:.5}, LOD {lod_step:.5}; ratios {ratios:?}; segments per chord {chords:?}");
    // The zoom also passes from every segment to chords of two (render/segment_lod.rs).
    assert!(chords[0] == 1 && chords[frames - 1] > 1, "no chords along the zoom: {chords:?}");
    // Near its floor (MIN_RATIO at this small view) the ratio may hold for a frame or two.
    assert!(ratios.windows(2).all(|w| w[1] <= w[0]) && ratios[frames - 1] < ratios[0], "the ratio did not fall along the zoom: {ratios:?}");
    assert!(lod_step <= 1.5 * full_step + 1e-4, "the LOD pops: {lod_step} against {full_step}");
}

#[test]
fn the_stats_report_what_each_style_drew() {
    let (style, _) = vkhr::hair::load("builtin:straight").unwrap();
    let prepared = drawn(&style);
    let s = settings(&["strand_ratio=0.5", "strand_lod=on"]);
    let (center, radius) = vkhr::render::framing_sphere(&prepared, &s);
    let near = Camera { eye: center + Vec3::new(0.0, 0.0, radius * 1.5), target: center, ..Camera::framing(center, radius, Some(1.5), &s, 1.0) };
    let ctx = context();
    let mut renderer = Renderer::new(ctx.clone(), &prepared, &style.shading, &s, &near, 32, 32).expect("renderer");
    let out = renderer.render(&s, &near, Submission::Single, false).expect("frame");
    // At 32x32 every pixel holds thousands of layers: a small subset (of the strand ratio's
    // half), the prefix of the load-time order below the target lod_layers / layers.
    let drawn = out.lod.strand_ratios[0];
    assert!(out.lod.strand_layers[0] > 100.0, "{:?}", out.lod.strand_layers);
    let target = s.lod_layers / out.lod.strand_layers[0];
    let (strands, _, _) = vkhr::hair::prepare::lod_prefix(&prepared.strand_ends, &prepared.lod.keys, 0.5, target);
    let expected = strands as f32 / prepared.strands as f32;
    eprintln!("drawn {drawn}, expected {expected}");
    assert!((drawn - expected).abs() < 1e-4 && drawn < 0.05, "{drawn} against {expected}");
    assert!(drawn >= 0.5 * vkhr::render::strand_lod::MIN_RATIO, "{drawn}");
    drop(renderer);
    assert_no_validation_errors(&ctx.validation);
}

#[test]
fn thinned_hair_sorts_as_large_a_share_of_each_list_as_the_whole_set() {
    let (style, _) = vkhr::hair::load("builtin:straight").unwrap();
    let runs = [
        settings(&["strand_lod=on"]),
        settings(&["strand_lod=on", "k_buffer=64"]),
        settings(&["strand_lod=off"]),
        // Cross-fading into the volume: the raymarched copy's fragments are in the list too.
        settings(&["strand_lod=on", "renderer=hybrid", "lod_near=2", "lod_far=6"]),
    ];
    let r = render_many(&style, &runs, 640, 360, Some(2.0));
    let k = |r: &Rendered| r.output.ppll.as_ref().unwrap().k_buffer;
    let drawn = r[0].output.lod.strand_ratios[0];
    eprintln!("strands drawn {drawn:.3}: k {} / {} / {} / {}", k(&r[0]), k(&r[1]), k(&r[2]), k(&r[3]));
    // A share r of the strands puts r of each pixel's layers in its list: k r of them.
    assert!(drawn < 0.3, "{drawn}");
    assert_eq!(k(&r[0]), ((16.0 * drawn).ceil() as u32).next_power_of_two().max(vkhr::render::resolve::MIN_LOD_K));
    assert!(k(&r[0]) < 16 && k(&r[1]) > k(&r[0]) && k(&r[1]) < 64, "{} {}", k(&r[0]), k(&r[1]));
    assert_eq!(k(&r[2]), 16, "every strand: k_buffer as set");
    assert!(r[3].output.lod.volume_instances > 0 && r[3].output.lod.raster_instances > 0, "{:?}", r[3].output.lod);
    assert_eq!(k(&r[3]), 16, "raymarched fragments in the list: k_buffer as set");
    // The kept strands are opaque enough that sorting four times as many changes little.
    let flip = vkhr::metrics::mean_flip(&r[1].pixels, &r[0].pixels, 640, 360);
    eprintln!("FLIP against the frame that sorts {}: {flip:.5}", k(&r[1]));
    assert!(flip < 0.003, "FLIP {flip}");
    assert!(r[0].pixels != r[1].pixels, "the k-buffer's size changed nothing");
}

/// Linear light summed over an RGBA8 sRGB image's colour channels.
fn total_light(image: &[u8]) -> f64 {
    image.chunks_exact(4).map(|p| (0..3).map(|c| vkhr::shading::srgb_to_linear(p[c] as f32 / 255.0) as f64).sum::<f64>()).sum()
}

#[test]
fn faint_hair_sends_the_light_of_the_reference() {
    // Nearly clear strands over black, lit only (no shadows, no occlusion): the image's light
    // is the hair's opacity, so a subset that stops too little or too much light shows, and
    // so does a linked list that loses faint fragments (each strand's alpha × coverage here
    // is mostly below 1/255). Measured: the LOD 0.997 of the reference's light, every strand
    // 0.993; with 8-bit linear alpha in the list every strand sent 0.349, and without the
    // LOD's opacity raise the subset 0.360.
    let content = vkhr::input::load_input("builtin:straight").expect("builtin").prepare();
    let ctx = context();
    let (w, h) = SIZE;
    let base = settings(&["hair_alpha=0.03", "background=0,0,0", "shadows=none", "ambient_occlusion=off"]);
    let camera = vkhr::bench::measure::camera(&content, &base, 4.0, w, h);
    // The reference as `--renderer reference` traces it, with these settings' shading (the
    // bench's ground truth would add shadows and occlusion).
    use vkhr::reference::{Progress, ReferenceOptions, ReferenceScene};
    let scene = ReferenceScene::new(&content, &base, &camera, w, h).expect("reference scene");
    let mut options = ReferenceOptions::new(&base, vkhr::reference::gpu_ao_radius(&content, &base));
    options.samples = 32;
    options.progress = Progress::Hidden;
    let reference = vkhr::reference::render(&scene, &base, &options).expect("reference");
    let truth = total_light(&reference.srgb);
    for (lod, bound) in [("strand_lod=on", 0.06), ("strand_lod=off", 0.06)] {
        let mut s = base.clone();
        s.apply(lod).unwrap();
        let m = vkhr::bench::measure::measure(&ctx, &content, &s, &camera, w, h, 0, 1).expect("render");
        let ratio = total_light(&m.image) / truth;
        eprintln!("{lod}: {ratio:.3} of the reference's light, strands drawn {}", m.strands);
        assert!((ratio - 1.0).abs() < bound, "{lod}: the hair sends {ratio:.3} of the reference's light");
    }
    assert_no_validation_errors(&ctx.validation);
}

#[test]
fn a_thinned_pixel_passes_the_light_of_the_strands_it_stands_for() {
    // Unlit black strands over white: a pixel's light is the light the strands over it let
    // through. Most of a thin strand's fragments cover their pixel in part (the anti-aliased
    // band), so the level of detail must raise each fragment's whole opacity (alpha ×
    // coverage), not the alpha before the coverage. Measured, the LOD's light over the full
    // set's, compute / lines: 1.19 / 1.20; raising the alpha alone, 1.68 / 1.66. What is
    // left over is the kept count's spread: (1 − a')^k averaged over k lets more through than
    // at its mean.
    let content = vkhr::input::load_input("builtin:straight").expect("builtin").prepare();
    let ctx = context();
    let (w, h) = SIZE;
    let light = |image: &[u8], mask: &[bool]| -> f64 {
        let lin = |v: u8| vkhr::shading::srgb_to_linear(v as f32 / 255.0) as f64;
        let covered = image.chunks_exact(4).zip(mask).filter(|(_, m)| **m);
        covered.map(|(p, _)| (0..3).map(|c| lin(p[c])).sum::<f64>()).sum::<f64>()
    };
    for rasterizer in ["compute", "lines"] {
        let base = settings(&["shadows=none", "ambient_occlusion=off", "background=1,1,1", "light_intensity=0,0,0", &format!("strand_rasterizer={rasterizer}")]);
        let (full, lod) = every_strand_and_subset(&ctx, &content, &base, 3.0, (w, h));
        // The hair: wherever the full set is not the white background.
        let mask: Vec<bool> = full.image.chunks_exact(4).map(|p| p[..3] != [255, 255, 255]).collect();
        let ratio = light(&lod.image, &mask) / light(&full.image, &mask);
        let drawn = lod.strands as f64 / full.strands as f64;
        eprintln!("{rasterizer}: strands drawn {drawn:.3}, light through the hair {ratio:.3} of the full set's");
        assert!(drawn < 0.1, "{rasterizer}: the level of detail kept {drawn:.3} of the strands");
        assert!((ratio - 1.0).abs() < 0.3, "{rasterizer}: the subset lets through {ratio:.3} of the full set's light");
    }
    assert_no_validation_errors(&ctx.validation);
}

#[test]
fn the_subsets_shadow_map_lights_the_hair_as_every_strands_does() {
    // White strands under ADSM alone (no AO, no Kajiya-Kay): a pixel's light is the shadow of
    // the strands it shows. The subset's map finds its first strand deeper than every strand's
    // (strand_lod::shadow_map_gap); ADSM counted from the mean gap nearer the light, which put
    // most texels' first strand in front of the hair's surface: the default view 0.68 of every
    // strand's light at 1280x720. From the median gap it is 0.86 (measured).
    let content = vkhr::input::load_input("builtin:straight").expect("builtin").prepare();
    let ctx = context();
    let base = settings(&["shading=shadows", "shadows=adsm", "lod_layers=32"]);
    let (full, lod) = every_strand_and_subset(&ctx, &content, &base, 4.0, (1280, 720));
    let background = full.image[..4].to_vec();
    let mask: Vec<bool> = full.image.chunks_exact(4).map(|p| p != &background[..]).collect();
    let (all, subset) = (mean_linear_red(&full.image, &mask), mean_linear_red(&lod.image, &mask));
    let drawn = lod.strands as f64 / full.strands as f64;
    eprintln!("strands drawn {drawn:.3}; mean light inside the hair: every strand {all:.4}, the subset {subset:.4} ({:.3})", subset / all);
    assert!(drawn < 0.3, "the level of detail kept {drawn:.3} of the strands");
    assert!((subset / all - 0.93).abs() < 0.13, "the subset's strands get {:.3} of every strand's light", subset / all);
    assert_no_validation_errors(&ctx.validation);
}

#[test]
fn measuring_in_turn_renders_what_measuring_alone_does() {
    // `vkhr bench --preset lod` measures LOD off and on frame by frame in turn, both renderers
    // alive: each must draw exactly the image, strands and fragments it draws alone.
    let content = vkhr::input::load_input("builtin:straight").expect("builtin").prepare();
    let ctx = context();
    let (w, h) = SIZE;
    let off = settings(&["strand_lod=off", "strand_ratio=0.2"]);
    let on = settings(&["strand_lod=on", "strand_ratio=0.2"]);
    let camera = vkhr::bench::measure::camera(&content, &on, 6.0, w, h);
    let alone: Vec<_> = [&off, &on].iter().map(|s| vkhr::bench::measure::measure(&ctx, &content, s, &camera, w, h, 1, 2).expect("render")).collect();
    let in_turn = vkhr::bench::measure::measure_interleaved(&ctx, &content, &[(&off, &camera), (&on, &camera)], w, h, 1, 3).expect("render");
    assert_eq!(in_turn.len(), 2);
    for (a, b) in alone.iter().zip(&in_turn) {
        assert_eq!((a.strands, a.ppll_fragments, a.hair_pixels), (b.strands, b.ppll_fragments, b.hair_pixels));
        assert!(a.image == b.image, "the image differs when measured in turn");
        assert!(b.frame_ms > 0.0 && b.passes.iter().any(|(p, _)| *p == "strands"), "{:?}", b.passes);
    }
    // The two settings differ (the comparison means something): fewer strands with the LOD.
    assert!(in_turn[1].strands < in_turn[0].strands, "{} against {}", in_turn[1].strands, in_turn[0].strands);
    assert_no_validation_errors(&ctx.validation);
}

/// Animation rewrites the positions and tangents every frame; a sway of zero must leave the
/// image as it is, level of detail included: each kept strand's opacity follows its density
/// factor, which the tangents carry through the animation pass untouched.
#[test]
fn hair_animated_by_a_sway_of_zero_draws_the_still_image() {
    let (style, _) = vkhr::hair::load("builtin:curly").unwrap();
    // The strands alone: without a volume (AO) or shadow map the two differ only in animation.
    let still = settings(&["ambient_occlusion=off", "shadows=none"]);
    let moving = settings(&["ambient_occlusion=off", "shadows=none", "animate=on", "animation_amplitude=0"]);
    // Near enough that each strand's kept share follows its density factor (far away most
    // are clamped to the smallest share, whatever their factor).
    let (w, h) = (320, 180);
    let a = render_many(&style, std::slice::from_ref(&still), w, h, Some(1.5)).pop().unwrap();
    let b = render_many(&style, std::slice::from_ref(&moving), w, h, Some(1.5)).pop().unwrap();
    let factors = &a.prepared.lod.factors;
    let spread = factors.iter().cloned().fold(f32::MIN, f32::max) / factors.iter().cloned().fold(f32::MAX, f32::min);
    let ratio = a.output.lod.strand_ratios[0];
    assert!(ratio < 0.9 && spread > 2.0, "the level of detail must thin strands of unequal density: ratio {ratio}, factors {spread:.1}x apart");
    assert_eq!(b.output.lod.strand_ratios[0], ratio);
    // Tangents recomputed on the GPU differ from the CPU's in the last bits only.
    let difference = mean_linear_difference(&a.pixels, &b.pixels);
    eprintln!("strands drawn {ratio:.3}; the moving frame differs by {difference:.6} (linear, mean)");
    assert!(difference < 1e-5, "a sway of zero changed the image by {difference} (linear, mean)");
}

/// `n` strands side by side along x, each of `segments` segments `length` long curling in the
/// xy plane by `bend` radians at every joint.
fn curling_strands(n: usize, segments: u32, length: f32, bend: f32) -> vkhr::hair::HairStyle {
    let mut style = segments_style(&[]);
    style.colors = None;
    for i in 0..n {
        let (mut p, mut heading) = (Vec3::new(0.3 * i as f32, 0.0, 0.0), -std::f32::consts::FRAC_PI_2);
        style.points.push(p);
        for _ in 0..segments {
            p += length * Vec3::new(heading.cos(), heading.sin(), 0.0);
            style.points.push(p);
            heading += bend;
        }
        style.strand_segments.push(segments);
    }
    style
}

/// The strands as the compute rasterizer's chords of `k` segments draw them
/// (render/segment_lod.rs): every k-th point from the root, then the last segment's two.
fn chord_points(style: &vkhr::hair::HairStyle, k: u32) -> vkhr::hair::HairStyle {
    let mut out = vkhr::hair::HairStyle { points: Vec::new(), strand_segments: Vec::new(), ..style.clone() };
    let mut first = 0usize;
    for &segments in &style.strand_segments {
        let n = segments as usize;
        let mut kept: Vec<usize> = (0..n - 1).step_by(k as usize).collect();
        kept.extend([n - 1, n]);
        kept.dedup();
        out.points.extend(kept.iter().map(|&i| style.points[first + i]));
        out.strand_segments.push(kept.len() as u32 - 1);
        first += n + 1;
    }
    out
}

#[test]
fn far_strands_are_drawn_as_chords_of_their_points() {
    // Curling strands whose segments cover under two pixels: the level of detail draws a few
    // of them as one chord. Its image is that of the strands cut down to the chords' points
    // drawn segment by segment (white, unshadowed: only where they cover counts), and it lies
    // within half a pixel of every segment's. Both are drawn under the level of detail with
    // `segment_lod=off`, which keeps its subset (here every strand) and its one fragment per
    // column, and draws every segment.
    // 42 segments: with chords of 2, 3 or 4 (41 is prime) the last would end at the tip,
    // which is drawn on its own.
    let style = curling_strands(12, 42, 0.05, 0.1);
    let camera = Camera { eye: Vec3::new(1.65, -0.55, 7.2), target: Vec3::new(1.65, -0.55, 0.0), up: Vec3::Y, fov_y: std::f32::consts::FRAC_PI_4, aspect: 16.0 / 9.0, near: 0.1, far: 100.0 };
    let (w, h) = (320, 180);
    let look = ["shadows=none", "ambient_occlusion=off", "shading=occlusion"];
    let on = settings(&[&look[..], &["strand_lod=on"]].concat());
    let unchorded = settings(&[&look[..], &["strand_lod=on", "segment_lod=off"]].concat());
    let single = |style: &vkhr::hair::HairStyle| vkhr::render::SceneContent::single(vkhr::hair::prepare::prepare(style), Default::default());
    let chords = render_scene(&single(&style), std::slice::from_ref(&on), &camera, w, h).pop().unwrap();
    let k = chords.output.lod.segments_per_chord[0];
    eprintln!("segments per chord {k}, strands drawn {}", chords.output.lod.strand_ratios[0]);
    assert!(k >= 2, "segments of under two pixels drawn one by one");
    assert_eq!(chords.output.lod.strand_ratios[0], 1.0, "sparse strands are all kept");
    let cut = render_scene(&single(&chord_points(&style, k)), std::slice::from_ref(&unchorded), &camera, w, h).pop().unwrap();
    let every = render_scene(&single(&style), std::slice::from_ref(&unchorded), &camera, w, h).pop().unwrap();
    assert_eq!(every.output.lod.segments_per_chord[0], 1);
    assert_eq!(every.output.lod.strand_ratios[0], 1.0);
    let bg = background_u8(&on);
    let covered = chords.count_not(bg);
    // One fragment per column: a pixel-wide band of the twelve strands (643 pixels).
    assert!(covered > 500, "{covered} hair pixels");
    let largest = chords.pixels.iter().zip(&cut.pixels).map(|(a, b)| a.abs_diff(*b)).max().unwrap();
    let flip = vkhr::metrics::mean_flip(&every.pixels, &chords.pixels, w, h);
    eprintln!("{covered} hair pixels; chords against their points' segments: largest difference {largest}; against every segment: FLIP {flip:.4}, mean 8-bit {:.3}", mae(&every.pixels, &chords.pixels));
    assert!(largest <= 1, "the chords differ from the segments between their points by {largest} / 255");
    assert!(flip < 0.01, "the chords differ from every segment by FLIP {flip}");
}

#[test]
fn a_sub_pixel_strand_under_the_level_of_detail_leaves_one_fragment_per_column() {
    // Twelve straight strands a pixel wide, turned by 15° each (flat, tilted and steep), one
    // per cell of a grid so none lies over another: too sparse to thin, so the level of detail
    // keeps them all, but it draws each as one fragment per column of its band (per row where
    // it is steep), at the pixel nearest its centre line, where the anti-aliased footprint
    // leaves two or three. That fragment stops the light the footprint's pixels would
    // together: unlit black strands over white take as much light from the image either way.
    let (w, h) = (320u32, 180u32);
    let camera = Camera { eye: Vec3::new(0.0, 0.0, 7.2), target: Vec3::ZERO, up: Vec3::Y, fov_y: std::f32::consts::FRAC_PI_4, aspect: w as f32 / h as f32, near: 0.1, far: 100.0 };
    let (length, segments) = (1.6f32, 6u32);
    let mut style = segments_style(&[]);
    style.colors = None;
    let mut ends = Vec::new();
    for k in 0..12 {
        let centre = Vec3::new(-3.9 + 2.6 * (k % 4) as f32, -1.9 + 1.9 * (k / 4) as f32, 0.0);
        let angle = (15.0 * k as f32).to_radians();
        let half = 0.5 * length * Vec3::new(angle.cos(), angle.sin(), 0.0);
        for i in 0..=segments {
            style.points.push(centre - half + 2.0 * half * (i as f32 / segments as f32));
        }
        style.strand_segments.push(segments);
        ends.push((centre - half, centre + half));
    }
    // Every point at full thickness: no tip fade, so every column's fragment passes.
    style.thickness = Some(vec![1.0; style.points.len()]);
    let look = ["shadows=none", "ambient_occlusion=off", "background=1,1,1", "light_intensity=0,0,0", "strand_rasterizer=compute"];
    let on = settings(&[&look[..], &["strand_lod=on"]].concat());
    let off = settings(&[&look[..], &["strand_lod=off"]].concat());
    let content = vkhr::render::SceneContent::single(vkhr::hair::prepare::prepare(&style), Default::default());
    let mut frames = render_scene(&content, &[on, off], &camera, w, h).into_iter();
    let (one, footprint) = (frames.next().unwrap(), frames.next().unwrap());
    assert_eq!(one.output.lod.strand_ratios[0], 1.0, "sparse strands are all kept");
    let fragments = |r: &common::Rendered| r.output.ppll.as_ref().expect("linked list").fragments;
    // The columns (rows) a strand spans: its projected extent along its major axis.
    let columns: f32 = ends
        .iter()
        .map(|&(a, b)| {
            let (p, q) = (camera.project(a, w, h).unwrap(), camera.project(b, w, h).unwrap());
            (q.x - p.x).abs().max((q.y - p.y).abs())
        })
        .sum();
    let (single, full) = (fragments(&one), fragments(&footprint));
    let covered = one.count_not([255, 255, 255]);
    eprintln!("columns {columns:.0}; fragments: one per column {single} ({covered} pixels), anti-aliased footprint {full}");
    // One per column, give or take a strand's end column each.
    assert!((single as f32 - columns).abs() <= 12.0 + 0.01 * columns, "{single} fragments for {columns:.0} columns");
    assert_eq!(covered, single, "a pixel holds at most one strand's fragment");
    assert!(full as f32 >= 1.8 * single as f32, "the footprint left {full} fragments, one per column {single}");
    // The light the strands take from the white image, in linear light.
    let taken = |image: &[u8]| -> f64 {
        let lin = |v: u8| vkhr::shading::srgb_to_linear(v as f32 / 255.0) as f64;
        image.chunks_exact(4).map(|p| (0..3).map(|c| 1.0 - lin(p[c])).sum::<f64>()).sum()
    };
    let ratio = taken(&one.pixels) / taken(&footprint.pixels);
    eprintln!("light taken, one per column over the footprint: {ratio:.4}");
    assert!((ratio - 1.0).abs() < 0.03, "one fragment per column takes {ratio:.4} of the footprint's light");
}
