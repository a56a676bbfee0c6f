//! The compute strand rasterizer (`strand_rasterizer = compute`, the default for transparent
//! anti-aliased strands) against the line pipeline and against the analytic coverage of a
//! line: a strand L pixels long and w wide covers L · w pixels, at every angle.

mod common;

use common::*;
use glam::Vec3;
use vkhr::hair::{self, prepare::prepare};
use vkhr::render::camera::Camera;
use vkhr::render::{Renderer, Submission};
use vkhr::settings::RenderSettings;
use vkhr::shader_interface::PPLL_CHUNK_NODES;

fn settings(assignments: &[&str]) -> RenderSettings {
    RenderSettings::from_assignments(assignments.iter().copied()).unwrap()
}

/// Both rasterizers on one renderer: (lines, compute). Without occlusion culling, chords and
/// one fragment per column, which only the compute rasterizer does (tests/occlusion.rs,
/// tests/strand_lod.rs): the two draw the same fragments.
fn both(style: &hair::HairStyle, extra: &[&str], width: u32, height: u32, distance: Option<f32>) -> (Rendered, Rendered) {
    let lines = settings(&[extra, &["strand_rasterizer=lines", "occlusion_culling=off"]].concat());
    // Chords and one fragment per column are the compute rasterizer's alone.
    let compute = settings(&[extra, &["strand_rasterizer=compute", "occlusion_culling=off", "segment_lod=off", "column_lod=off"]].concat());
    let mut r = render_many(style, &[lines, compute], width, height, distance);
    let compute = r.pop().unwrap();
    (r.pop().unwrap(), compute)
}

#[test]
fn the_compute_rasterizer_draws_the_line_pipelines_image() {
    let (curly, _) = hair::load("builtin:curly").unwrap();
    // More strands than a CPU driver's invocations (render/strands.rs): the compute rasterizer's
    // grid stride draws the rest (with one strand per invocation the fragments fell short).
    assert!(curly.strands() > 2 * vkhr::render::strands::CPU_STRAND_INVOCATIONS as usize);
    let cases: [(&str, &[&str], Option<f32>); 6] = [
        ("default view", &[], None),
        // The camera inside the hair: segments cross the near plane and are clipped.
        ("inside the hair", &[], Some(0.5)),
        ("world widths", &["width_mode=world", "thickness_scale=3"], None),
        ("wide strands", &["strand_width=5"], None),
        ("hybrid blend", &["renderer=hybrid", "lod_near=2", "lod_far=8"], Some(5.0)),
        // Every strand: the compute rasterizer gives each copy its own strand level of detail,
        // the line pipeline's one draw the nearest copy's (tested apart below).
        ("dithered hybrid, a crowd", &["renderer=hybrid", "lod_dither=on", "instances=4", "lod_near=1", "lod_far=8", "strand_lod=off"], Some(1.5)),
    ];
    for (name, extra, distance) in cases {
        let (lines, compute) = both(&curly, extra, 160, 120, distance);
        for r in [&lines, &compute] {
            assert!(r.output.passes.iter().any(|(p, _)| *p == "strands"), "{name}: no strands drawn");
        }
        let (a, b) = (lines.output.ppll.unwrap(), compute.output.ppll.unwrap());
        let difference = mae(&lines.pixels, &compute.pixels);
        eprintln!("{name}: fragments {} lines, {} compute; hair pixels {} / {}; MAE {difference:.4}", a.fragments, b.fragments, lines.output.hair_pixels, compute.output.hair_pixels);
        assert!(a.fragments > 1000, "{name}: nothing drawn ({a:?})");
        // The same band of pixels: the two differ only where a segment ends (the line
        // pipeline's wide lines end along the minor axis, the band across the strand).
        let ratio = b.fragments as f64 / a.fragments as f64;
        assert!((ratio - 1.0).abs() < 0.02, "{name}: {} fragments against {}", b.fragments, a.fragments);
        // Nodes: the line pipeline takes one per fragment; the compute rasterizer reserves up
        // to PPLL_CHUNK_NODES at a time per invocation (a strand and copy) and leaves less than
        // a chunk of each unused, which the pool holds and the stats do not count as fragments.
        assert_eq!(a.nodes, a.fragments, "{name}: {a:?}");
        let copies = if name.contains("crowd") { 4 } else { 1 };
        let most_unused = (PPLL_CHUNK_NODES as u64 - 1) * (curly.strand_segments.len() * copies) as u64;
        assert!(b.nodes >= b.fragments && b.nodes - b.fragments <= most_unused && b.capacity >= b.nodes, "{name}: {b:?}");
        let pixels = compute.output.hair_pixels as f64 / lines.output.hair_pixels.max(1) as f64;
        assert!((pixels - 1.0).abs() < 0.01, "{name}: hair pixels {} against {}", compute.output.hair_pixels, lines.output.hair_pixels);
        // Mean absolute difference in 8-bit units over every channel.
        assert!(difference < 0.1, "{name}: MAE {difference:.4}");
    }
}

/// Pixels per world unit at the origin for `summed_coverage`'s camera.
const SIZE: u32 = 128;

fn camera() -> Camera {
    Camera { eye: Vec3::new(0.0, 0.0, 4.0), target: Vec3::ZERO, up: Vec3::Y, fov_y: 0.8, aspect: 1.0, near: 0.05, far: 100.0 }
}

/// White strands (single segments) on black, opaque, unshaded; returns the summed linear
/// coverage of the frame.
fn summed_coverage(segments: &[(Vec3, Vec3)], extra: &[&str]) -> f64 {
    let mut style = segments_style(&segments.iter().map(|&(a, b)| (a, b, Vec3::ONE)).collect::<Vec<_>>());
    style.thickness = Some(vec![0.01; 2 * segments.len()]);
    let prepared = prepare(&style);
    let mut s = settings(&["background=0,0,0", "hair_alpha=1", "shading=ao", "ambient_occlusion=off", "shadows=none"]);
    for e in extra {
        s.apply(e).unwrap();
    }
    let camera = camera();
    let ctx = context();
    let mut renderer = Renderer::new(ctx.clone(), &prepared, &style.shading, &s, &camera, SIZE, SIZE).expect("renderer");
    let out = renderer.render(&s, &camera, Submission::PerPass, true).expect("frame");
    drop(renderer);
    assert_no_validation_errors(&ctx.validation);
    let pixels = out.pixels.unwrap();
    pixels.chunks_exact(4).map(|p| vkhr::shading::srgb_to_linear(p[0] as f32 / 255.0) as f64).sum()
}

#[test]
fn a_strand_covers_its_length_times_its_width_at_every_angle() {
    // Box-filtered coverage sampled at pixel centres is exact only on average over where the
    // line falls within a pixel (a 45-degree line through pixel centres covers 12% more):
    // four parallel strands, a quarter of a pixel apart in their offsets, average that out.
    let camera = camera();
    let pixel = {
        let a = camera.project(Vec3::ZERO, SIZE, SIZE).unwrap();
        let b = camera.project(Vec3::new(0.1, 0.0, 0.0), SIZE, SIZE).unwrap();
        (b.x - a.x) / 0.1
    };
    for width in [1.0f32, 2.5] {
        for degrees in [0.0f32, 20.0, 45.0, 70.0, 90.0] {
            let (sin, cos) = degrees.to_radians().sin_cos();
            let along = Vec3::new(cos, sin, 0.0);
            let across = Vec3::new(-sin, cos, 0.0);
            let segments: Vec<(Vec3, Vec3)> = (0..4)
                .map(|i| {
                    let centre = across * ((i as f32 - 1.5) * 8.25 / pixel);
                    (centre - along * 0.5, centre + along * 0.5)
                })
                .collect();
            let length: f64 = segments
                .iter()
                .map(|&(a, b)| {
                    let (pa, pb) = (camera.project(a, SIZE, SIZE).unwrap(), camera.project(b, SIZE, SIZE).unwrap());
                    (pa.truncate() - pb.truncate()).length() as f64
                })
                .sum();
            let want = length * width as f64;
            for rasterizer in ["compute", "lines"] {
                let sum = summed_coverage(&segments, &[&format!("strand_width={width}"), &format!("strand_rasterizer={rasterizer}")]);
                eprintln!("{rasterizer}, width {width}, {degrees} degrees: {sum:.1} px of coverage, {want:.1} expected");
                // Within a pixel of length at each end of each strand, and 3% across (the
                // remaining sampling error and 8-bit steps).
                let bound = 8.0 * width as f64 + 0.03 * want;
                assert!((sum - want).abs() < bound, "{rasterizer}, width {width}, {degrees} degrees: {sum:.1} px against {want:.1}");
            }
        }
    }
}

#[test]
fn strands_that_cross_the_near_plane_keep_the_part_in_front() {
    // A strand from behind the camera to in front of it: only the visible part is drawn, as
    // the line pipeline clips it.
    let strand = [(Vec3::new(0.2, -0.3, 6.0), Vec3::new(-0.2, 0.3, -2.0))];
    let compute = summed_coverage(&strand, &["strand_rasterizer=compute"]);
    let lines = summed_coverage(&strand, &["strand_rasterizer=lines"]);
    eprintln!("coverage through the near plane: compute {compute:.1}, lines {lines:.1}");
    assert!(lines > 20.0, "the line pipeline drew {lines:.1}");
    assert!((compute - lines).abs() < 0.05 * lines + 2.0, "compute {compute:.1} against lines {lines:.1}");
}

#[test]
fn each_copy_of_a_crowd_draws_the_strands_its_own_distance_needs() {
    // The line pipeline's one instanced draw gives every copy the nearest one's subset; the
    // compute rasterizer gives each copy its own (far copies fewer, more opaque strands).
    let (straight, _) = hair::load("builtin:straight").unwrap();
    let (lines, compute) = both(&straight, &["instances=9", "strand_lod=on", "camera_pitch=30"], 320, 180, Some(1.0));
    let (a, b) = (lines.output.ppll.unwrap(), compute.output.ppll.unwrap());
    let (ra, rb) = (lines.output.lod.strand_ratios[0], compute.output.lod.strand_ratios[0]);
    let difference = mae(&lines.pixels, &compute.pixels);
    eprintln!("crowd: share drawn {ra:.3} (nearest copy's, every copy) against {rb:.3} (mean of the copies'); fragments {} against {}; hair pixels {} / {}; MAE {difference:.4}", a.fragments, b.fragments, lines.output.hair_pixels, compute.output.hair_pixels);
    assert!(ra < 1.0, "the nearest copy draws every strand: the crowd is too close to test ({ra})");
    assert!(rb < 0.95 * ra, "the copies' mean share {rb} against the nearest copy's {ra}");
    assert!((b.fragments as f64) < 0.95 * a.fragments as f64, "{} fragments against {}", b.fragments, a.fragments);
    // The subsets stop the same light: the image stays.
    let pixels = compute.output.hair_pixels as f64 / lines.output.hair_pixels.max(1) as f64;
    assert!((pixels - 1.0).abs() < 0.03, "hair pixels {} against {}", compute.output.hair_pixels, lines.output.hair_pixels);
    assert!(difference < 1.0, "MAE {difference:.4}");
}
