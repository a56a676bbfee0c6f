//! Meshes: exact Lambert colour where a mesh is in front, hair (strands and volume) hidden
//! behind it, hair shadows on a floor, and a mesh's shadow on the hair.

mod common;

use common::*;
use glam::Vec3;
use vkhr::hair::prepare::prepare;
use vkhr::mesh::Mesh;
use vkhr::render::camera::Camera;
use vkhr::render::uniforms::{linear_to_srgb, srgb_to_linear};
use vkhr::render::{PreparedStyle, SceneContent};
use vkhr::settings::RenderSettings;

/// The mesh shader's ambient floor (shaders/meshes/mesh.frag).
const AMBIENT: f32 = 0.18;

fn settings(assignments: &[&str]) -> RenderSettings {
    let mut s = RenderSettings::default();
    for a in assignments {
        s.apply(a).unwrap_or_else(|e| panic!("{e}"));
    }
    s
}

/// A rectangle through `center` spanned by `u` and `v` (half extents), facing u x v.
fn quad(center: Vec3, u: Vec3, v: Vec3, srgb: [f32; 3]) -> Mesh {
    let n = u.cross(v).normalize();
    Mesh {
        name: "quad".into(),
        positions: vec![center - u - v, center + u - v, center + u + v, center - u + v],
        normals: vec![n; 4],
        indices: vec![0, 1, 2, 0, 2, 3],
        albedo: Vec3::from(srgb).map(srgb_to_linear),
    }
}

fn scene(hair: &vkhr::hair::HairStyle, meshes: Vec<Mesh>) -> SceneContent {
    SceneContent { styles: vec![PreparedStyle { hair: prepare(hair), hints: Default::default(), width: None }], meshes, ..Default::default() }
}

fn camera(eye: Vec3, target: Vec3, aspect: f32) -> Camera {
    Camera { eye, target, up: Vec3::Y, fov_y: 40f32.to_radians(), aspect, near: 0.5, far: 200.0 }
}

/// The mesh colour the shader must produce, 8-bit sRGB.
fn lambert_srgb(albedo_srgb: [f32; 3], normal: Vec3, to_light: Vec3, shadow: f32) -> [u8; 3] {
    let lambert = normal.dot(to_light.normalize()).max(0.0);
    albedo_srgb.map(|c| (linear_to_srgb(srgb_to_linear(c) * (AMBIENT + (1.0 - AMBIENT) * lambert * shadow)) * 255.0).round() as u8)
}

fn close(a: [u8; 4], b: [u8; 3], tolerance: i32) -> bool {
    (0..3).all(|i| (a[i] as i32 - b[i] as i32).abs() <= tolerance)
}

#[test]
fn a_mesh_in_front_shows_its_lambert_colour_and_hides_the_hair_on_every_path() {
    let hair = patch_style(Vec3::new(0.0, 5.0, 0.0), 16, 0.6, 10.0, 5, Vec3::new(0.6, 0.4, 0.2));
    let albedo = [0.3, 0.6, 0.9];
    let card = quad(Vec3::new(0.0, 0.0, 8.0), Vec3::X * 2.0, Vec3::Y * 2.0, albedo);
    let (w, h) = (128, 96);
    let cam = camera(Vec3::new(0.0, 0.0, 40.0), Vec3::ZERO, w as f32 / h as f32);
    let light = Vec3::new(1.0, 2.0, 3.0);
    let base = ["shadows=none", "ambient_occlusion=false", "light_direction=1,2,3"];
    let expected = lambert_srgb(albedo, Vec3::Z, light, 1.0);
    for extra in [["renderer=raster", "transparency=true"], ["renderer=raster", "transparency=false"], ["renderer=raymarch", "transparency=true"]] {
        let s = settings(&[&base[..], &extra[..]].concat());
        let with = render_scene(&scene(&hair, vec![card.clone()]), std::slice::from_ref(&s), &cam, w, h).pop().unwrap();
        let without = render_scene(&scene(&hair, vec![]), std::slice::from_ref(&s), &cam, w, h).pop().unwrap();
        let centre = with.pixel(w / 2, h / 2);
        assert!(close(centre, expected, 1), "{extra:?}: centre {centre:?}, expected {expected:?}");
        assert!(!close(without.pixel(w / 2, h / 2), expected, 8), "{extra:?}: the hair alone looks like the card");
        // The card hides hair: fewer hair pixels, by about the card's area on screen.
        let hidden = without.output.hair_pixels - with.output.hair_pixels;
        assert!(hidden > 150, "{extra:?}: the card hid only {hidden} hair pixels");
        // Outside the card nothing changed.
        assert_eq!(with.pixel(4, 4), without.pixel(4, 4), "{extra:?}");
        assert!(with.output.passes.iter().any(|(n, _)| *n == "meshes"), "{extra:?}");
    }
}

#[test]
fn hair_shadows_a_floor_and_a_mesh_shadows_the_hair() {
    // Light from above and behind onto a floor under a hanging patch: the shadow falls on the
    // floor in front of it, in view.
    let hair = patch_style(Vec3::new(0.0, 5.0, 0.0), 20, 0.5, 10.0, 5, Vec3::new(0.6, 0.4, 0.2));
    let albedo = [0.7, 0.7, 0.7];
    let floor = quad(Vec3::new(0.0, -6.0, 0.0), Vec3::Z * 20.0, Vec3::X * 20.0, albedo);
    assert!(floor.normals[0].y > 0.99);
    let (w, h) = (128, 96);
    let cam = camera(Vec3::new(0.0, 30.0, 45.0), Vec3::new(0.0, -4.0, 0.0), w as f32 / h as f32);
    let base = ["renderer=raster", "ambient_occlusion=false", "light_direction=0,1,-1"];
    let images = render_scene(
        &scene(&hair, vec![floor.clone()]),
        &[settings(&[&base[..], &["shadows=none"]].concat()), settings(&[&base[..], &["shadows=adsm"]].concat())],
        &cam,
        w,
        h,
    );
    let to_light = Vec3::new(0.0, 1.0, -1.0);
    let lit_floor = lambert_srgb(albedo, Vec3::Y, to_light, 1.0);
    let (lit, shadowed) = (&images[0], &images[1]);
    // No shadow acne: the lit floor far from the hair keeps its exact colour.
    // (The outer quarters of the picture are far from the hair's shadow.)
    let outer = (0..h).flat_map(|y| (0..w / 4).chain(3 * w / 4..w).map(move |x| (x, y)));
    let acne = outer.filter(|&(x, y)| close(lit.pixel(x, y), lit_floor, 1) && !close(shadowed.pixel(x, y), lit_floor, 1)).count();
    assert_eq!(acne, 0, "the floor shadows itself");
    let ambient_floor = lambert_srgb(albedo, Vec3::Y, to_light, 0.0);
    let (mut floor_pixels, mut darker, mut too_dark) = (0, 0, 0);
    for y in 0..h {
        for x in 0..w {
            if !close(lit.pixel(x, y), lit_floor, 1) {
                continue; // hair, or the background
            }
            floor_pixels += 1;
            let p = shadowed.pixel(x, y);
            if (p[0] as i32) < lit_floor[0] as i32 - 20 {
                darker += 1;
            }
            if (p[0] as i32) < ambient_floor[0] as i32 - 1 {
                too_dark += 1;
            }
        }
    }
    assert!(floor_pixels > 2000, "only {floor_pixels} floor pixels");
    assert!(darker > 40, "the hair's shadow darkened only {darker} floor pixels");
    assert!(darker * 4 < floor_pixels, "{darker} of {floor_pixels} floor pixels shadowed: the whole floor is dark");
    assert_eq!(too_dark, 0, "a shadow went below the ambient floor");
    // The far corner of the floor is lit either way.
    assert!(close(shadowed.pixel(2, h - 2), lit_floor, 1) || !close(lit.pixel(2, h - 2), lit_floor, 1));

    // A wall between the light (+X) and the hair darkens the hair; the same wall out of the
    // light's path does not.
    let side = settings(&["renderer=raster", "ambient_occlusion=false", "shadows=adsm", "light_direction=1,0,0"]);
    let cam = camera(Vec3::new(0.0, 0.0, 40.0), Vec3::ZERO, w as f32 / h as f32);
    let wall = |z: f32| quad(Vec3::new(9.0, 0.0, z), Vec3::Z * 7.0, Vec3::Y * 7.0, [0.5, 0.5, 0.5]);
    let blocked = render_scene(&scene(&hair, vec![wall(0.0)]), std::slice::from_ref(&side), &cam, w, h).pop().unwrap();
    let open = render_scene(&scene(&hair, vec![wall(-30.0)]), std::slice::from_ref(&side), &cam, w, h).pop().unwrap();
    let bg = background_u8(&side);
    let hair_brightness = |r: &Rendered| {
        let (mut sum, mut n) = (0u64, 0u64);
        for y in 0..h {
            // The hair's half of the picture (the wall is right of it).
            for x in 0..w / 2 + 10 {
                let p = r.pixel(x, y);
                if p[..3] != bg {
                    sum += p[..3].iter().map(|&c| c as u64).sum::<u64>();
                    n += 1;
                }
            }
        }
        assert!(n > 300, "only {n} hair pixels");
        sum as f64 / n as f64
    };
    let (dark, bright) = (hair_brightness(&blocked), hair_brightness(&open));
    assert!(dark < 0.8 * bright, "hair behind the wall {dark:.1}, in the open {bright:.1}");
}

#[test]
fn the_head_scene_renders_from_the_command_line() {
    let png = std::path::PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("head.png");
    let json = png.with_extension("json");
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/head.ron");
    let run = |args: &[&str]| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_vkhr"))
            .args([scene, "--headless", "--width", "96", "--height", "72", "--set", "transparency=false", "--set", "camera_yaw=20"])
            .args(args)
            .arg("--stats")
            .arg(&json)
            .env("VKHR_VALIDATE", "1")
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_str::<serde_json::Value>(&std::fs::read_to_string(&json).unwrap()).unwrap()
    };
    let stats = run(&["--screenshot", png.to_str().unwrap()]);
    assert_eq!(stats["meshes"], 1);
    assert_eq!(stats["validation_errors"], 0);
    assert!(stats["passes"]["meshes"].as_f64().unwrap() > 0.0);
    let image = image::open(&png).unwrap().to_rgba8();
    // From the front the face is in the middle of the picture: skin, not hair or background.
    let p = image.get_pixel(48, 30).0;
    assert!(p[0] > p[2] + 10 && p[0] > 60, "centre pixel {p:?} is not the head's skin tone");
}

/// The strands' widths reach the shadow map: strands over a floor are drawn into it as many
/// texels wide as they are in the world, so the floor's summed shadow grows with
/// `thickness_scale` in world mode (1 texel against 4) and with `strand_width` in pixel mode
/// (a pixel's world width at the hair's distance), not with the thickness there; and a
/// translucent strand stops light in only its share of its texels.
#[test]
fn the_shadow_map_draws_the_strands_widths_and_coverage() {
    // 40 strands along x at y = 0, 0.5 apart in z, each 0.034 thick: about one texel of the
    // 1024² map around the scene (radius ≈ 17, so a texel is ≈ 0.034).
    let strands: Vec<(Vec3, Vec3, Vec3)> = (0..40)
        .map(|i| {
            let z = (i as f32 - 19.5) * 0.5;
            (Vec3::new(-8.0, 0.0, z), Vec3::new(8.0, 0.0, z), Vec3::splat(0.5))
        })
        .collect();
    let mut hair = segments_style(&strands);
    hair.thickness = Some(vec![0.034; hair.points.len()]);
    let mut translucent = hair.clone();
    translucent.default_transparency = 0.5;
    let albedo = [0.7, 0.7, 0.7];
    let floor = quad(Vec3::new(0.0, -3.0, 0.0), Vec3::Z * 12.0, Vec3::X * 12.0, albedo);
    let (w, h) = (96, 96);
    let cam = Camera { eye: Vec3::new(0.0, 40.0, 0.0), target: Vec3::new(0.0, -3.0, 0.0), up: Vec3::Z, fov_y: 40f32.to_radians(), aspect: 1.0, near: 0.5, far: 200.0 };
    let to_light = Vec3::new(0.0, 1.0, 0.5);
    let lit_floor = lambert_srgb(albedo, Vec3::Y, to_light, 1.0);
    let base = ["renderer=raster", "ambient_occlusion=off", "light_direction=0,1,0.5", "shadows=adsm"];
    let darkening = |hair: &vkhr::hair::HairStyle, width: &[&str]| -> i64 {
        let with = |shadows: &str| settings(&[&base[..], width, &[shadows]].concat());
        let images = render_scene(&scene(hair, vec![floor.clone()]), &[with("shadows=none"), with("shadows=adsm")], &cam, w, h);
        let (lit, shadowed) = (&images[0], &images[1]);
        let floor_pixels = (0..h).flat_map(|y| (0..w).map(move |x| (x, y))).filter(|&(x, y)| close(lit.pixel(x, y), lit_floor, 1));
        floor_pixels.map(|(x, y)| lit.pixel(x, y)[0] as i64 - shadowed.pixel(x, y)[0] as i64).sum()
    };
    let one = darkening(&hair, &["width_mode=world", "thickness_scale=1"]);
    let four = darkening(&hair, &["width_mode=world", "thickness_scale=4"]);
    // A pixel at the strands' distance (40) is 2 tan(20°) 40 / 96 ≈ 0.30 wide: a strand of a
    // ninth of a pixel spans one texel, of four ninths four.
    let pixel_one = darkening(&hair, &["width_mode=pixels", "strand_width=0.111"]);
    let pixel_four = darkening(&hair, &["width_mode=pixels", "strand_width=0.444"]);
    let pixel_thick = darkening(&hair, &["width_mode=pixels", "strand_width=0.444", "thickness_scale=4"]);
    let half = darkening(&translucent, &["width_mode=world", "thickness_scale=4"]);
    eprintln!("floor shadow summed: world ×1 {one}, ×4 {four}, pixel 1 texel {pixel_one}, 4 texels {pixel_four}, ×4 thickness {pixel_thick}; half-transparent ×4 {half}");
    assert!(one > 0 && pixel_one > 0, "one-texel strands cast no shadow");
    for (name, ratio) in [("world", four as f64 / one as f64), ("pixel", pixel_four as f64 / pixel_one as f64)] {
        assert!((2.5..=6.0).contains(&ratio), "{name} mode: 4× the width cast {ratio:.2}× the shadow");
    }
    assert_eq!(pixel_four, pixel_thick, "pixel mode's shadow map follows the thickness");
    // Colour alpha 0.5: the strands hold about half their texels, so the floor loses clearly
    // less light (measured 0.65× in sRGB steps; drawn into every texel they cast 1.34×).
    let share = half as f64 / four as f64;
    assert!((0.35..=0.8).contains(&share), "half-transparent strands cast {share:.2}× the opaque ones' shadow");
}
