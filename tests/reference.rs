//! The reference path tracer against exact answers (a sheet of strands, two sheets composited,
//! a Lambert card), against itself (threads, progressive sums), and against the GPU (the
//! supersampled rasterizer, and one strand's Kajiya-Kay colour).

mod common;

use common::*;
use glam::Vec3;
use vkhr::hair::prepare::prepare;
use vkhr::hair::{HairStyle, ShadingHints};
use vkhr::mesh::Mesh;
use vkhr::reference::{self, Progress, ReferenceImage, ReferenceOptions, ReferenceScene};
use vkhr::render::camera::Camera;
use vkhr::render::content::PreparedStyle;
use vkhr::render::SceneContent;
use vkhr::settings::RenderSettings;
use vkhr::shading::{kajiya_kay, linear_to_srgb8, srgb_to_linear3};

fn settings(assignments: &[&str]) -> RenderSettings {
    let mut s = RenderSettings::default();
    for a in assignments {
        s.apply(a).unwrap_or_else(|e| panic!("{a}: {e}"));
    }
    s
}

fn options(samples: u32) -> ReferenceOptions {
    ReferenceOptions { samples, ao_radius: 0.0, threads: None, progress: Progress::Hidden, mesh_ao: false }
}

/// A camera at (0, 0, `distance`) looking at the origin.
fn face_on(distance: f32, fov_degrees: f32, width: u32, height: u32) -> Camera {
    Camera {
        eye: Vec3::new(0.0, 0.0, distance),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y: fov_degrees.to_radians(),
        aspect: width as f32 / height as f32,
        near: distance * 0.1,
        far: distance * 10.0,
    }
}

/// World units per pixel per unit depth for `camera` over `height` rows.
fn pixel_size(camera: &Camera, height: u32) -> f32 {
    2.0 * (camera.fov_y * 0.5).tan() / height as f32
}

/// Vertical strands (one segment each, far longer than the view is tall) at depth `depth`
/// whose centres project to the image columns `columns`, all of thickness `thickness`
/// (so no tip fade), one colour (sRGB) and opacity.
#[allow(clippy::too_many_arguments)]
fn sheet(camera: &Camera, width: u32, height: u32, depth: f32, columns: &[f32], thickness: f32, color: Vec3, alpha: f32) -> HairStyle {
    let k = pixel_size(camera, height);
    let z = camera.eye.z - depth;
    let mut style = segments_style(&[]);
    for &c in columns {
        let x = (c - width as f32 * 0.5) * k * depth;
        style.points.extend([Vec3::new(x, -depth, z), Vec3::new(x, depth, z)]);
        style.strand_segments.push(1);
    }
    let n = style.points.len();
    style.thickness = Some(vec![thickness; n]);
    style.colors = Some(vec![color; n]);
    style.transparency = Some(vec![1.0 - alpha; n]);
    style
}

fn content(styles: &[HairStyle], meshes: Vec<Mesh>) -> SceneContent {
    let styles = styles.iter().map(|s| PreparedStyle { hair: prepare(s), hints: ShadingHints::default(), width: None }).collect();
    SceneContent { styles, meshes, ..Default::default() }
}

/// The mean of channel `c` over the image and its standard error, from the two independent
/// half images: the full image is their mean, so each pixel's variance is E[(A − B)²] / 4.
fn mean_and_error(image: &ReferenceImage, c: usize) -> (f64, f64) {
    let n = image.linear.len() as f64;
    let mean = image.linear.iter().map(|p| p[c] as f64).sum::<f64>() / n;
    let [a, b] = &image.halves;
    let var: f64 = a.iter().zip(b).map(|(a, b)| ((a[c] - b[c]) as f64).powi(2) / 4.0).sum::<f64>() / (n * n);
    (mean, var.sqrt())
}

fn render_reference(content: &SceneContent, s: &RenderSettings, camera: &Camera, width: u32, height: u32, opts: &ReferenceOptions) -> ReferenceImage {
    let scene = ReferenceScene::new(content, s, camera, width, height).expect("reference scene");
    reference::render(&scene, s, opts).expect("reference render")
}

/// Unlit white on black: every strand a ray stops on shades 1 (`shading=shadows` with
/// `shadows=none`), so the image's mean is the coverage times α.
fn white_on_black(extra: &[&str]) -> RenderSettings {
    let mut a = vec!["shading=shadows", "shadows=none", "ambient_occlusion=off", "background=0,0,0", "hair_alpha=1"];
    a.extend_from_slice(extra);
    settings(&a)
}

/// One sheet of parallel strands, w wide and s apart, filling the view: mean = α · w / s, in
/// pixel mode exactly, in world mode with each strand's own projected width (a ribbon facing
/// the ray at angle θ off the view axis projects sec θ wider).
#[test]
fn a_sheet_of_strands_covers_alpha_times_width_over_spacing() {
    let (width, height) = (120u32, 60u32);
    let camera = face_on(10.0, 20.0, width, height);
    let k = pixel_size(&camera, height);
    let (spacing, alpha) = (5.0f32, 0.6f32);
    // Centres mid-period, so the image's edges cut no strand.
    let columns: Vec<f32> = (0..(width as usize / 5)).map(|i| i as f32 * spacing + 2.5).collect();
    for mode in ["pixels", "world"] {
        let w_pixels = 1.5f32;
        let thickness = w_pixels * k * 10.0; // 1.5 pixels at the view's centre, in world units
        let s = white_on_black(&[&format!("width_mode={mode}"), "strand_width=1.5"]);
        let style = sheet(&camera, width, height, 10.0, &columns, thickness, Vec3::ONE, alpha);
        let image = render_reference(&content(&[style], vec![]), &s, &camera, width, height, &options(64));
        let drawn: f64 = columns
            .iter()
            .map(|&c| {
                if mode == "pixels" {
                    w_pixels as f64
                } else {
                    let x = (c - width as f32 * 0.5) * k; // tan θ
                    w_pixels as f64 * (1.0 + (x as f64).powi(2)).sqrt()
                }
            })
            .sum();
        let expected = alpha as f64 * drawn / width as f64;
        let (mean, error) = mean_and_error(&image, 0);
        assert!(error > 0.0 && error < 0.01 * expected, "{mode}: standard error {error}");
        assert!((mean - expected).abs() <= 4.0 * error + 1e-5, "{mode}: mean {mean:.5}, expected {expected:.5} ± {error:.5}");
        // Every sample is white or black, so the channels agree and alpha is the mean too.
        let (g, _) = mean_and_error(&image, 1);
        assert!((g - mean).abs() < 1e-9);
        let coverage = image.linear.iter().map(|p| p[3] as f64).sum::<f64>() / image.linear.len() as f64;
        assert!((coverage - mean).abs() < 1e-6, "{coverage} vs {mean}");
    }
}

/// Two sheets, red (α 0.6) in front of green (α 0.8), 2 pixels wide every 5, the back one
/// shifted by a pixel so that a pixel of each period overlaps: red = α₁·2/5 and green =
/// α₂·(1/5 + (1 − α₁)·1/5), the over operator's answer.
#[test]
fn two_sheets_composite_with_the_over_operator() {
    let (width, height) = (100u32, 50u32);
    let camera = face_on(10.0, 20.0, width, height);
    let periods = (width / 5) as usize;
    let front: Vec<f32> = (0..periods).map(|i| i as f32 * 5.0 + 1.5).collect();
    let back: Vec<f32> = (0..periods).map(|i| i as f32 * 5.0 + 2.5).collect();
    // Kajiya-Kay with the light along the view axis (T ⟂ L) and no specular: each strand shows
    // its base colour.
    let s = settings(&[
        "shadows=none", "ambient_occlusion=off", "background=0,0,0", "hair_alpha=1", "strand_width=2",
        "light_direction=0,0,1", "light_intensity=0,0,0",
    ]);
    let red = sheet(&camera, width, height, 10.0, &front, 1.0, Vec3::X, 0.6);
    let green = sheet(&camera, width, height, 14.0, &back, 1.0, Vec3::Y, 0.8);
    let image = render_reference(&content(&[green, red], vec![]), &s, &camera, width, height, &options(64));
    let expected = [0.6 * 2.0 / 5.0, 0.8 * (1.0 / 5.0 + 0.4 / 5.0), 0.0];
    for (c, want) in expected.iter().enumerate() {
        let (mean, error) = mean_and_error(&image, c);
        assert!((mean - want).abs() <= 4.0 * error + 1e-5, "channel {c}: {mean:.5} vs {want:.5} ± {error:.5}");
        if c < 2 {
            assert!(error > 0.0 && error < 0.02 * want, "channel {c}: error {error}");
        }
    }
    // The order matters: green in front of red gives other means.
    let red = sheet(&camera, width, height, 14.0, &back, 1.0, Vec3::X, 0.6);
    let green = sheet(&camera, width, height, 10.0, &front, 1.0, Vec3::Y, 0.8);
    let swapped = render_reference(&content(&[red, green], vec![]), &s, &camera, width, height, &options(64));
    let expected = [0.6 * (1.0 / 5.0 + 0.2 / 5.0), 0.8 * 2.0 / 5.0];
    for (c, want) in expected.iter().enumerate() {
        let (mean, error) = mean_and_error(&swapped, c);
        assert!((mean - want).abs() <= 4.0 * error + 1e-5, "swapped, channel {c}: {mean:.5} vs {want:.5} ± {error:.5}");
    }
}

fn patch() -> HairStyle {
    patch_style(Vec3::new(0.0, 1.0, 0.0), 6, 0.12, 2.0, 4, Vec3::new(0.75, 0.5, 0.3))
}

fn framed(content: &SceneContent, s: &RenderSettings, width: u32, height: u32) -> Camera {
    let (center, radius) = content.framing_sphere(s);
    Camera::framing(center, radius, None, s, width as f32 / height as f32)
}

/// The same bytes on one thread and on two, and after adds of 4 + 12 samples as after 16.
#[test]
fn the_image_does_not_depend_on_threads_or_on_how_samples_are_added() {
    let c = content(&[patch()], vec![]);
    let s = settings(&["shadows=adsm", "ambient_occlusion=on"]);
    let (width, height) = (48, 40);
    let camera = framed(&c, &s, width, height);
    let scene = ReferenceScene::new(&c, &s, &camera, width, height).unwrap();
    let mut opts = options(16);
    opts.ao_radius = 0.3;
    opts.threads = Some(1);
    let one = reference::render(&scene, &s, &opts).unwrap();
    opts.threads = Some(2);
    let two = reference::render(&scene, &s, &opts).unwrap();
    assert_eq!(one.srgb, two.srgb);
    assert_eq!(one.linear, two.linear);
    assert_eq!(one.rays, two.rays);
    let mut accumulator = reference::Accumulator::new(&scene);
    accumulator.add(&scene, &s, &opts, 4).unwrap();
    accumulator.add(&scene, &s, &opts, 12).unwrap();
    let progressive = accumulator.image();
    assert_eq!(progressive.samples, 16);
    assert_eq!(progressive.linear, one.linear);
    // Something was drawn, shadowed and occluded (more rays than camera rays).
    assert!(one.hair_mask.iter().filter(|&&m| m).count() > 50);
    assert!(one.rays > (width * height * 16) as u64);
    // Another seed stream would differ: the halves are not copies of each other.
    assert_ne!(one.halves[0], one.halves[1]);
    // A progress callback sees every row.
    let rows = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
    let seen = rows.clone();
    opts.progress = Progress::Callback(std::sync::Arc::new(move |_, total| {
        assert_eq!(total, 40);
        seen.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }));
    opts.samples = 1;
    reference::render(&scene, &s, &opts).unwrap();
    assert_eq!(rows.load(std::sync::atomic::Ordering::Relaxed), 40);
    // Settings that shape the geometry must match the scene's.
    let wider = settings(&["strand_width=2"]);
    assert!(reference::render(&scene, &wider, &opts).is_err());
}

/// A card between the eye and the hair hides the hair behind it; its colour is Lambert's,
/// albedo · (0.18 + 0.82 · max(n·l, 0)), lit from the front and (two-sided) from behind.
#[test]
fn a_mesh_card_hides_the_hair_and_is_lambert() {
    let style = patch();
    let hair = prepare(&style);
    // A square card in the plane z = z_card, in front of the patch (seen from +z).
    let z_card = hair.bounds_max.z + 0.3;
    let albedo = srgb_to_linear3(Vec3::new(0.6, 0.4, 0.2));
    let normal = Vec3::new(0.0, 0.0, 1.0);
    let card = Mesh {
        name: "card".into(),
        positions: vec![
            Vec3::new(-0.15, 0.2, z_card),
            Vec3::new(0.15, 0.2, z_card),
            Vec3::new(0.15, 0.8, z_card),
            Vec3::new(-0.15, 0.8, z_card),
        ],
        normals: vec![normal; 4],
        indices: vec![0, 1, 2, 0, 2, 3],
        albedo,
    };
    let c = SceneContent { styles: vec![PreparedStyle { hair, hints: ShadingHints::default(), width: None }], meshes: vec![card], ..Default::default() };
    let (width, height) = (64, 64);
    for (light, cosine) in [("0,0.6,0.8", 0.8f32), ("0,0.6,-0.8", 0.0)] {
        let s = settings(&["camera_yaw=0", "camera_pitch=0", "shadows=none", "ambient_occlusion=off", &format!("light_direction={light}")]);
        let camera = framed(&c, &s, width, height);
        let image = render_reference(&c, &s, &camera, width, height, &options(16));
        let want = albedo * (0.18 + 0.82 * cosine);
        let mut inside = 0;
        for y in 0..height {
            for x in 0..width {
                // Pixels whose whole area lies on the card.
                let corners = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)].map(|(dx, dy)| {
                    let (o, d) = pixel_ray(&camera, width, height, x as f32 + dx, y as f32 + dy);
                    let t = (z_card - o.z) / d.z;
                    let p = o + d * t;
                    p.x.abs() < 0.15 && (0.2..0.8).contains(&p.y)
                });
                if corners.iter().all(|&c| c) {
                    let i = (y * width + x) as usize;
                    assert!(!image.hair_mask[i], "hair seen through the card at ({x}, {y})");
                    let got = Vec3::from_slice(&image.linear[i][..3]);
                    assert!((got - want).abs().max_element() < 1e-5, "({x}, {y}): {got} vs Lambert {want}");
                    inside += 1;
                }
            }
        }
        // The card covers about 70 whole pixels of this 64x64 view.
        assert!(inside > 50, "only {inside} pixels inside the card");
        // Around the card, the hair shows.
        assert!(image.hair_mask.iter().filter(|&&m| m).count() > 200);
    }
}

/// The ray through image point (x, y) (pixels, y down), by hand from the camera's fields.
fn pixel_ray(camera: &Camera, width: u32, height: u32, x: f32, y: f32) -> (Vec3, Vec3) {
    let forward = (camera.target - camera.eye).normalize();
    let right = forward.cross(camera.up).normalize();
    let up = right.cross(forward);
    let half_y = (camera.fov_y * 0.5).tan();
    let half_x = half_y * camera.aspect;
    let nx = 2.0 * x / width as f32 - 1.0;
    let ny = 1.0 - 2.0 * y / height as f32;
    (camera.eye, (forward + right * (nx * half_x) + up * (ny * half_y)).normalize())
}

/// The rasterizer rendered at 4× the size (with 4× the strand width, so the same strands in
/// world units) and box-downsampled in linear light against the reference at 1×.
fn raster_against_reference(mode: &str) {
    let c = content(&[patch()], vec![]);
    let (width, height) = (96u32, 96u32);
    let base = ["shadows=none", "ambient_occlusion=off", "camera_pitch=0", "camera_yaw=20"];
    let mut one = base.to_vec();
    let width_mode = format!("width_mode={mode}");
    one.push(&width_mode);
    let s = settings(&one);
    let camera = framed(&c, &s, width, height);
    let mut big = s.clone();
    big.apply(&format!("strand_width={}", s.strand_width * 4.0)).unwrap();
    let raster = render_scene(&c, std::slice::from_ref(&big), &camera, width * 4, height * 4).pop().unwrap();
    assert_eq!(raster.output.ppll.unwrap().dropped, 0);
    let downsampled = vkhr::metrics::downsample_linear(&raster.pixels, width * 4, height * 4, 4);
    let image = render_reference(&c, &s, &camera, width, height, &options(256));
    let flip = vkhr::metrics::mean_flip(&downsampled, &image.srgb, width, height);
    let inside = vkhr::metrics::mean_flip_masked(&downsampled, &image.srgb, width, height, &image.hair_mask);
    let noise = image.noise_flip;
    eprintln!("{mode}: FLIP(raster, reference) = {flip:.4} (hair {inside:.4}), noise FLIP {noise:.4}");
    // The reference's own error against the converged image is about noise / 2; the raster's
    // exact layers (at most 6 here, within the k-buffer) and box coverage leave it a small
    // difference of its own. A mismatch of width, opacity or shading is several times this.
    assert!(noise > 0.0 && noise < 0.1, "noise {noise}");
    assert!(flip <= 2.0 * noise + 0.01, "FLIP(raster, reference) {flip} against noise {noise}");
}

#[test]
fn the_supersampled_rasterizer_agrees_with_the_reference_in_pixel_mode() {
    raster_against_reference("pixels");
}

/// World widths: the 4x supersampled view gets the same world widths (4x the pixels).
#[test]
fn the_supersampled_rasterizer_agrees_with_the_reference_in_world_mode() {
    raster_against_reference("world");
}

/// One strand through the real GPU path (opaque, aliased, unshadowed, no AO) has, at each of
/// its pixels, the 8-bit colour of `shading::kajiya_kay` (±1) evaluated where the pixel sees it.
#[test]
fn the_gpu_strand_colour_is_the_cpu_kajiya_kay() {
    let color = Vec3::new(0.7, 0.45, 0.3);
    let (a, b) = (Vec3::new(-0.6, -2.0, 0.3), Vec3::new(0.4, 2.0, -0.2));
    let style = segments_style(&[(a, b, color)]);
    let s = settings(&[
        "transparency=off", "antialiasing=off", "shadows=none", "ambient_occlusion=off", "light_direction=0.4,0.5,0.8",
        "light_intensity=0.6,0.55,0.5", "specular_exponent=12", "camera_yaw=10", "camera_pitch=5",
    ]);
    let (width, height) = (160, 200);
    let r = render(&style, &s, width, height);
    let camera = r.camera;
    let tangent = (b - a).normalize();
    let light = Vec3::from(s.light_direction).normalize();
    let intensity = Vec3::from(s.light_intensity);
    let base = srgb_to_linear3(color);
    let bg = background_u8(&s);
    // Half widths large enough for any ray's closest approach (finite: inf - inf is NaN).
    let ribbon = reference::ribbon::Ribbon { p0: a, hw0: 1e18, e: b - a, hw1: 1e18 };
    let mut checked = 0;
    let mut worst = 0.0f32;
    for y in 0..height {
        for x in 0..width {
            let pixel = r.pixel(x, y);
            if pixel[..3] == bg {
                continue;
            }
            // Where this pixel's centre sees the strand: the closest approach of its ray.
            let (o, d) = pixel_ray(&camera, width, height, x as f32 + 0.5, y as f32 + 0.5);
            let Some(hit) = ribbon.intersect(o, d, 0.0, f32::INFINITY) else { continue };
            let point = a + (b - a) * hit.s;
            let shaded = kajiya_kay(base, intensity, 12.0, tangent, light, (point - camera.eye).normalize());
            for ch in 0..3 {
                let want = linear_to_srgb8(shaded[ch]);
                let diff = (pixel[ch] as f32 - want as f32).abs();
                worst = worst.max(diff);
                assert!(diff <= 1.0, "({x}, {y}) channel {ch}: GPU {} vs CPU {want}", pixel[ch]);
            }
            checked += 1;
        }
    }
    // An aliased line one pixel wide, about 100 rows long in this view.
    assert!(checked > 60, "only {checked} strand pixels");
    eprintln!("{checked} strand pixels, worst difference {worst}");
}

/// `instances` copies the scene on the GPU's grid: seen from above, four copies of a flat
/// patch cover about four times the area of one (world widths, so the covered area scales
/// with the inverse square of the distance, which framing the crowd changes).
#[test]
fn instances_are_copied_on_the_grid() {
    let flat: Vec<(Vec3, Vec3, Vec3)> = (0..8).map(|i| (Vec3::new(-1.0, 0.0, i as f32 * 0.25 - 1.0), Vec3::new(1.0, 0.0, i as f32 * 0.25 - 1.0), Vec3::ONE)).collect();
    let mut style = segments_style(&flat);
    style.thickness = Some(vec![0.05; style.points.len()]);
    let c = content(&[style], vec![]);
    let (width, height) = (128, 128);
    let area = |instances: u32| {
        let s = settings(&["shadows=none", "ambient_occlusion=off", "camera_pitch=89", "width_mode=world", &format!("instances={instances}")]);
        let camera = framed(&c, &s, width, height);
        let image = render_reference(&c, &s, &camera, width, height, &options(4));
        image.linear.iter().map(|p| p[3] as f64).sum::<f64>() * (camera.eye - camera.target).length_squared() as f64
    };
    let ratio = area(4) / area(1);
    assert!((3.5..4.5).contains(&ratio), "4 copies cover {ratio:.2} times the area of one");
}

/// `--renderer reference` headless: the PNG is the library's image of the same scene, camera
/// and samples (AO included, at the GPU's radius), and `--stats` reports the tracer's figures.
#[test]
fn the_command_line_reference_is_the_library_reference() {
    let dir = std::env::temp_dir().join(format!("vkhr-reference-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (png, json) = (dir.join("truth.png"), dir.join("truth.json"));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_vkhr"))
        .args(["builtin:curly", "--renderer", "reference", "--headless", "--width", "64", "--height", "48", "--set", "reference_samples=4", "--screenshot"])
        .arg(&png)
        .arg("--stats")
        .arg(&json)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stats: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(stats["renderer"], "reference");
    assert_eq!(stats["samples"], 4);
    assert!(stats["rays"].as_u64().unwrap() > 64 * 48 * 4, "{stats}");
    let noise = stats["noise_flip"].as_f64().unwrap();
    assert!(noise > 0.0 && noise < 0.5, "{stats}");

    let content = vkhr::input::load_input("builtin:curly").unwrap().prepare();
    let s = settings(&["reference_samples=4"]);
    let camera = framed(&content, &s, 64, 48);
    let scene = ReferenceScene::new(&content, &s, &camera, 64, 48).unwrap();
    let opts = ReferenceOptions { progress: Progress::Hidden, ..ReferenceOptions::new(&s, reference::gpu_ao_radius(&content, &s)) };
    let image = reference::render(&scene, &s, &opts).unwrap();
    let decoded = image::open(&png).unwrap().to_rgba8();
    assert!(decoded.as_raw() == &image.srgb, "the PNG differs from the library's image");
    let _ = std::fs::remove_dir_all(&dir);
}
