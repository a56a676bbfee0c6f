//! The first strand pass on lavapipe: coverage, the shared assets, lighting, determinism,
//! and a three-strand scene against a CPU evaluation of projection + Kajiya-Kay.

mod common;

use common::*;
use glam::{Mat4, Vec3, Vec4};
use vkhr::hair;
use vkhr::settings::RenderSettings;

#[test]
fn default_style_covers_a_plausible_fraction_of_the_view() {
    let (style, _) = hair::load("builtin:straight").unwrap();
    assert!(style.strands() >= 50_000);
    let settings = RenderSettings::default();
    let r = render(&style, &settings, 320, 180);
    let total = (r.width * r.height) as f64;
    let fraction = r.output.hair_pixels as f64 / total;
    // Framed at ~60% of the view height, long hair covers a good part of the view but not all.
    assert!((0.08..0.6).contains(&fraction), "hair covers {:.1}% of the view", fraction * 100.0);
    // The GPU's count of covered pixels agrees with the image: a few faint fragments may
    // round to the background colour, none may appear where no hair is.
    let visible = r.count_not(background_u8(&settings));
    assert!(visible <= r.output.hair_pixels && visible * 100 >= r.output.hair_pixels * 97, "{visible} vs {}", r.output.hair_pixels);
    assert!(r.output.passes.iter().any(|(name, _)| *name == "strands"));
}

#[test]
fn every_shared_tressfx_asset_loads_and_renders() {
    let dir = shared_assets();
    let cases = [
        ("ponytail/ponytail.tfxproj", Some(24_665)),
        ("bear/bear.tfx", Some(48_113)),
        ("testhair1/TestHair1.tfx", Some(10_027)),
        ("ratboy/Ratboy_mohawk.tfx", Some(2_228)),
    ];
    for (file, strands) in cases {
        let path = dir.join(file);
        let (style, _) = hair::load(path.to_str().unwrap()).unwrap_or_else(|e| panic!("{e}"));
        if let Some(n) = strands {
            assert_eq!(style.strands(), n, "{file}");
        }
        let settings = RenderSettings::default();
        let r = render(&style, &settings, 256, 144);
        let fraction = r.output.hair_pixels as f64 / (256.0 * 144.0);
        assert!(fraction > 0.02, "{file}: hair covers only {:.2}% of the view", fraction * 100.0);
        assert!(fraction < 0.9, "{file}: hair covers {:.2}% of the view", fraction * 100.0);
    }
}

/// Brightness-weighted centroid (x, y) of the pixels brighter than `threshold` (0..255).
fn highlight_centroid(r: &Rendered, threshold: f32) -> Option<(f32, f32)> {
    let (mut sx, mut sy, mut sw) = (0.0, 0.0, 0.0);
    for y in 0..r.height {
        for x in 0..r.width {
            let p = r.pixel(x, y);
            let l = 0.2126 * p[0] as f32 + 0.7152 * p[1] as f32 + 0.0722 * p[2] as f32;
            if l > threshold {
                sx += x as f32 * l;
                sy += y as f32 * l;
                sw += l;
            }
        }
    }
    (sw > 0.0).then(|| (sx / sw, sy / sw))
}

#[test]
fn moving_the_light_moves_the_specular_highlight() {
    let (style, _) = hair::load("builtin:straight").unwrap();
    let mut base = RenderSettings::default();
    // Dark hair and a strong light, so that bright pixels are specular highlights.
    base.apply("hair_color=0.05,0.05,0.05").unwrap();
    base.apply("light_intensity=2,2,2").unwrap();
    // Unshadowed: this is about where Kajiya-Kay puts the highlight.
    base.apply("shadows=none").unwrap();
    // From behind, a light high above puts the highlight on the crown; a low one, on the
    // hanging lengths.
    base.apply("camera_yaw=180").unwrap();
    let mut above = base.clone();
    above.apply("light_direction=0,1,-1").unwrap();
    let mut below = base.clone();
    below.apply("light_direction=0,-0.2,-1").unwrap();
    let r = render_many(&style, &[above, below], 320, 180, None);
    let a = highlight_centroid(&r[0], 60.0).expect("a highlight with the light above");
    let b = highlight_centroid(&r[1], 60.0).expect("a highlight with the light below");
    let shift = ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
    assert!(b.1 > a.1, "the low light's highlight is not lower: {a:?} vs {b:?}");
    assert!(shift > 20.0, "the highlight moved only {shift:.1} px: {a:?} vs {b:?}");
    assert_ne!(r[0].pixels, r[1].pixels);
}

#[test]
fn the_same_input_renders_bit_identically_twice() {
    let (style, _) = hair::load("builtin:curly").unwrap();
    // The strands, and the raymarcher over a volume of thousands of bricks (its build walks
    // several per workgroup, in the order the scatter's threads first touched them).
    let raymarch = {
        let mut s = RenderSettings::default();
        s.apply("renderer=raymarch").unwrap();
        s.apply("volume_resolution=192").unwrap();
        s
    };
    for settings in [RenderSettings::default(), raymarch] {
        let first = render(&style, &settings, 320, 180);
        let second = render(&style, &settings, 320, 180);
        assert!(first.output.hair_pixels > 0);
        assert!(first.pixels == second.pixels, "two renders of the same input differ ({:?})", settings.renderer);
    }
}

fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}
fn linear_to_srgb(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.0031308 { c * 12.92 } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 }
}

/// Kajiya-Kay written out independently of the shader (REFERENCE.md §5).
fn kajiya_kay(color: Vec3, intensity: Vec3, p: f32, t: Vec3, l: Vec3, v: Vec3) -> Vec3 {
    let (ctl, ctv) = (t.dot(l), t.dot(v));
    let (stl, stv) = ((1.0 - ctl * ctl).max(0.0).sqrt(), (1.0 - ctv * ctv).max(0.0).sqrt());
    color * stl + intensity * (ctl * ctv + stl * stv).max(0.0).powf(p)
}

/// World → pixel with a hand-built look-at and Vulkan perspective (not the renderer's code).
#[allow(clippy::too_many_arguments)]
fn cpu_project(eye: Vec3, target: Vec3, fov_y: f32, aspect: f32, near: f32, far: f32, p: Vec3, w: u32, h: u32) -> Vec3 {
    let f = (target - eye).normalize();
    let s = f.cross(Vec3::Y).normalize();
    let u = s.cross(f);
    let rel = p - eye;
    let view = Vec3::new(rel.dot(s), rel.dot(u), -rel.dot(f));
    let g = 1.0 / (fov_y * 0.5).tan();
    let clip = Vec4::new(g / aspect * view.x, -g * view.y, far / (near - far) * view.z + near * far / (near - far), -view.z);
    let _ = Mat4::IDENTITY;
    Vec3::new((clip.x / clip.w + 1.0) * 0.5 * w as f32, (clip.y / clip.w + 1.0) * 0.5 * h as f32, clip.z / clip.w)
}

/// Three separated single-segment strands with different directions, each with its own
/// shading that varies along it (the view direction does).
fn three_strands() -> Vec<(Vec3, Vec3, Vec3)> {
    let red = Vec3::new(0.8, 0.2, 0.1);
    let green = Vec3::new(0.2, 0.7, 0.3);
    let blue = Vec3::new(0.2, 0.3, 0.9);
    vec![
        (Vec3::new(-3.0, -4.0, 0.0), Vec3::new(-2.0, 4.0, 0.5), red),
        (Vec3::new(0.0, -4.0, 1.0), Vec3::new(0.5, 4.0, -1.0), green),
        (Vec3::new(2.5, -3.0, -0.5), Vec3::new(4.0, 3.5, 0.0), blue),
    ]
}

/// The pixel of a row that holds a mostly vertical strand's colour, given the projected
/// centre's pixel: for aliased lines the first drawn within a pixel of it (line rasterisation
/// rules pick one of the neighbours).
fn first_drawn(r: &Rendered, px: i64, py: i64, w: u32, bg: [u8; 3]) -> Option<[u8; 4]> {
    (px - 1..=px + 1).filter(|&x| x >= 0 && x < w as i64).map(|x| r.pixel(x as u32, py as u32)).find(|pix| pix[..3] != bg)
}

/// Finds the pixel of a row that shows a strand: given the render, the projected centre's
/// pixel (x, y), the view's width and the background.
type PickPixel = fn(&Rendered, i64, i64, u32, [u8; 3]) -> Option<[u8; 4]>;

/// For strands three pixels wide: the pixel under the centre line, fully covered.
fn centre(r: &Rendered, px: i64, py: i64, w: u32, _bg: [u8; 3]) -> Option<[u8; 4]> {
    (px >= 0 && px < w as i64).then(|| r.pixel(px as u32, py as u32))
}

/// Renders single-segment, mostly vertical `strands` (from, to, colour) lit from `light` with
/// Kajiya-Kay exponent `exponent` and checks the pixel `pick` finds at nine points along each
/// against a CPU projection and Kajiya-Kay, within `tolerance` 8-bit sRGB steps.
fn check_strands(strands: &[(Vec3, Vec3, Vec3)], light: &str, exponent: f32, assignments: &[&str], pick: PickPixel, tolerance: f32) {
    check_straight_strands(strands, 1, light, exponent, assignments, pick, tolerance);
}

/// `check_strands` for straight strands of `segments` equal segments each.
fn check_straight_strands(strands: &[(Vec3, Vec3, Vec3)], segments: u32, light: &str, exponent: f32, assignments: &[&str], pick: PickPixel, tolerance: f32) {
    let mut style = segments_style(strands);
    style.strand_segments = vec![segments; strands.len()];
    style.points = strands.iter().flat_map(|&(a, b, _)| (0..=segments).map(move |i| a.lerp(b, i as f32 / segments as f32))).collect();
    style.colors = Some(strands.iter().flat_map(|&(_, _, c)| std::iter::repeat_n(c, segments as usize + 1)).collect());
    // Full thickness at both ends: no tip fade, so an opaque strand stays opaque.
    style.thickness = Some(vec![1.0; style.points.len()]);
    let mut settings = RenderSettings::default();
    for s in assignments {
        settings.apply(s).unwrap();
    }
    settings.apply(&format!("light_direction={light}")).unwrap();
    settings.apply("light_intensity=0.6,0.6,0.6").unwrap();
    settings.apply(&format!("specular_exponent={exponent}")).unwrap();
    let (w, h) = (320, 240);
    let r = render(&style, &settings, w, h);
    let cam = r.camera;
    let light = Vec3::from(settings.light_direction).normalize();
    let intensity = Vec3::from(settings.light_intensity);
    let bg = background_u8(&settings);

    let mut checked = 0;
    for &(a, b, color) in strands {
        let tangent = (b - a).normalize();
        let linear = Vec3::new(srgb_to_linear(color.x), srgb_to_linear(color.y), srgb_to_linear(color.z));
        for i in 1..10 {
            let t = i as f32 / 10.0;
            let world = a.lerp(b, t);
            let p = cpu_project(cam.eye, cam.target, cam.fov_y, cam.aspect, cam.near, cam.far, world, w, h);
            let (px, py) = (p.x.floor() as i64, p.y.floor() as i64);
            let hit = pick(&r, px, py, w, bg).unwrap_or_else(|| panic!("no hair pixel near the projection ({:.1}, {:.1})", p.x, p.y));
            // Shade where the strand crosses the centre of the pixel's row (the projection is
            // monotonic along a mostly vertical strand), not at the sample point half a pixel off.
            let row_y = |t: f32| cpu_project(cam.eye, cam.target, cam.fov_y, cam.aspect, cam.near, cam.far, a.lerp(b, t), w, h).y;
            let rising = row_y(1.0) > row_y(0.0);
            let (mut lo, mut hi) = (0.0f32, 1.0f32);
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                if (row_y(mid) < py as f32 + 0.5) == rising { lo = mid } else { hi = mid }
            }
            let v = (a.lerp(b, 0.5 * (lo + hi)) - cam.eye).normalize();
            let shaded = kajiya_kay(linear, intensity, exponent, tangent, light, v);
            let expected = [shaded.x, shaded.y, shaded.z].map(|c| linear_to_srgb(c) * 255.0);
            for c in 0..3 {
                let diff = (hit[c] as f32 - expected[c]).abs();
                assert!(diff <= tolerance, "channel {c} at ({px},{py}): GPU {} vs CPU {:.1} ({assignments:?})", hit[c], expected[c]);
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 9 * strands.len());
    // Nothing but the three lines is drawn: covered pixels ≈ an aliased line's one per step
    // along its major axis, or an anti-aliased band's length times its width plus a pixel
    // (coverage reaches half a pixel past each edge).
    let band = settings.strand_width + 1.0;
    let expected_pixels: f32 = strands
        .iter()
        .map(|&(a, b, _)| {
            let pa = cpu_project(cam.eye, cam.target, cam.fov_y, cam.aspect, cam.near, cam.far, a, w, h);
            let pb = cpu_project(cam.eye, cam.target, cam.fov_y, cam.aspect, cam.near, cam.far, b, w, h);
            let (dx, dy) = ((pa.x - pb.x).abs(), (pa.y - pb.y).abs());
            if settings.antialiasing { dx.hypot(dy) * band } else { dx.max(dy) }
        })
        .sum();
    let got = r.output.hair_pixels as f32;
    let slack = if settings.antialiasing { 6.0 * band } else { 6.0 };
    assert!((got - expected_pixels).abs() <= slack, "{got} hair pixels, lines project to {expected_pixels:.1} ({assignments:?})");
}

#[test]
fn three_strands_match_a_cpu_projection_and_kajiya_kay() {
    // Opaque, aliased, unshadowed lines: each pixel is exactly the shaded strand colour.
    check_strands(&three_strands(), "0.3,0.8,0.5", 20.0, &["transparency=off", "antialiasing=off", "shadows=none"], first_drawn, 3.0);
}

#[test]
fn the_compute_rasterizer_matches_a_cpu_projection_and_kajiya_kay() {
    // Through the compute rasterizer and the linked list: opaque strands three pixels wide,
    // so the pixel under the centre line shows the strand's colour alone. One step more than
    // the line pipeline's bound: the list stores colours in 8 bits (of their square roots).
    check_strands(&three_strands(), "0.3,0.8,0.5", 20.0, &COMPUTE_OPAQUE, centre, 4.0);
}

/// Opaque, unshadowed strands three pixels wide through the compute rasterizer.
const COMPUTE_OPAQUE: [&str; 6] = ["hair_alpha=1", "strand_width=3", "strand_lod=off", "shadows=none", "ambient_occlusion=off", "strand_rasterizer=compute"];

#[test]
fn a_highlight_between_two_vertices_is_where_kajiya_kay_puts_it() {
    // One vertical strand of 7 segments (each about 6° of the view), lit at right angles to
    // it: the highlight lies where the view is at right angles too, at the eye's height, and
    // at exponent 300 it is under 4° wide, so it falls between vertices. Both rasterizers
    // shade each pixel from cosines interpolated between vertices (common/kajiya_kay.glsl),
    // which hold it to a small fraction of a degree; a colour lit per vertex and interpolated
    // misses it.
    let strand = [(Vec3::new(0.0, -4.0, 0.0), Vec3::new(0.0, 4.0, 0.0), Vec3::new(0.3, 0.2, 0.1))];
    check_straight_strands(&strand, 7, "1,0,1", 300.0, &["transparency=off", "antialiasing=off", "shadows=none"], first_drawn, 3.0);
    check_straight_strands(&strand, 7, "1,0,1", 300.0, &COMPUTE_OPAQUE, centre, 4.0);
}

/// Hair whose box reaches nearer than the near plane is drawn wherever it projects beyond
/// it: the linked list's resolve and the composite walk only the box's projection cut at the
/// near plane (render/screen_rect.rs), whose widest part lies at the plane itself.
#[test]
fn hair_through_the_near_plane_is_drawn_wherever_it_projects_beyond_it() {
    let orange = Vec3::new(0.9, 0.5, 0.1);
    // Four strands along the long edges of a 2 x 2 x 9.5 box, from z = -8 to 1.5, seen down
    // the z axis from z = 10 with the near plane at z = 1.2: their near ends are cut, and what
    // is drawn of them reaches farthest out on screen just beyond the plane (±1 at depth 8.8),
    // outside the projection of the box's corners beyond it (±1 at depth 18).
    let strands: Vec<(Vec3, Vec3, Vec3)> = [(-1.0f32, -1.0f32), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)]
        .iter()
        .map(|&(x, y)| (Vec3::new(x * 0.98, y * 0.98, -8.0), Vec3::new(x * 0.98, y * 0.98, 1.5), orange))
        .collect();
    let style = segments_style(&strands);
    let content = vkhr::render::SceneContent::single(vkhr::hair::prepare::prepare(&style), Default::default());
    let camera = vkhr::render::camera::Camera { eye: Vec3::new(0.0, 0.0, 10.0), target: Vec3::ZERO, up: Vec3::Y, fov_y: 0.5, aspect: 4.0 / 3.0, near: 8.8, far: 40.0 };
    let mut settings = RenderSettings::default();
    for s in ["shadows=none", "strand_width=3", "hair_alpha=1"] {
        settings.apply(s).unwrap();
    }
    let (w, h) = (320, 240);
    let r = render_scene(&content, std::slice::from_ref(&settings), &camera, w, h).pop().unwrap();
    let bg = background_u8(&settings);
    let mut checked = 0;
    for &(a, b, _) in &strands {
        // From just beyond the near plane (z = 1.2) back to the far end.
        for i in 0..=10 {
            let world = Vec3::new(a.x, a.y, 1.15 - 0.9 * i as f32);
            let p = cpu_project(camera.eye, camera.target, camera.fov_y, camera.aspect, camera.near, camera.far, world, w, h);
            let (px, py) = (p.x.floor() as i64, p.y.floor() as i64);
            let around: Vec<[u8; 4]> = (py - 1..=py + 1)
                .flat_map(|y| (px - 1..=px + 1).map(move |x| (x, y)))
                .filter(|&(x, y)| x >= 0 && y >= 0 && x < w as i64 && y < h as i64)
                .map(|(x, y)| r.pixel(x as u32, y as u32))
                .collect();
            assert!(around.iter().any(|pix| pix[..3] != bg), "no hair near the projection ({:.1}, {:.1}) of {world}", p.x, p.y);
            checked += 1;
        }
        let _ = b;
    }
    assert_eq!(checked, 44);
    // Nearer than the plane nothing is drawn: the strands' cut ends (z = 1.5 would project at
    // ±1 / 8.5 of the half view) leave the view's corners beyond them empty.
    let cut = cpu_project(camera.eye, camera.target, camera.fov_y, camera.aspect, camera.near, camera.far, Vec3::new(0.98, 0.98, 1.45), w, h);
    let (cx, cy) = (cut.x.round() as u32, cut.y.round() as u32);
    assert!(cx < w && cy < h);
    assert_eq!(r.pixel(cx, cy)[..3], bg, "a strand drawn nearer than the near plane at ({cx}, {cy})");
}
