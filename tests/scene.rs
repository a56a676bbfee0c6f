//! RON scenes: every shipped scene loads, transforms and materials apply, the command line
//! overrides the scene, relative paths resolve, and bad scenes get one-line errors.

use std::path::{Path, PathBuf};
use std::process::Command;
use vkhr::scene;

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("scenes");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenes")
}

#[test]
fn every_shipped_scene_loads() {
    let mut count = 0;
    for entry in std::fs::read_dir(scenes_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("ron") {
            continue;
        }
        let s = scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(!s.styles.is_empty() && s.styles.iter().all(|st| st.style.strands() > 0), "{}", path.display());
        count += 1;
    }
    assert!(count >= 6, "only {count} scenes");
    let ponytail = scene::load(&scenes_dir().join("ponytail.ron")).unwrap();
    assert_eq!(ponytail.styles.iter().map(|s| s.style.strands()).sum::<usize>(), 24_665);
    assert_eq!(ponytail.settings.fov, 25.0);
    assert_eq!(ponytail.camera_distance, Some(2.67));
}

#[test]
fn transforms_and_materials_apply_to_each_entry() {
    let s = scene::load(&scenes_dir().join("pair.ron")).unwrap();
    // Two entries, two styles: each keeps its own transform, colour, alpha and material.
    assert_eq!(s.styles.len(), 2);
    let (a, b) = (&s.styles[0].absolute(), &s.styles[1].absolute());
    assert_eq!((a.strands(), b.strands()), (50_000, 20_000));
    let mean_x = |pts: &[glam::Vec3]| pts.iter().map(|p| p.x).sum::<f32>() / pts.len() as f32;
    assert!(mean_x(&a.points) < -10.0 && mean_x(&b.points) > 10.0);
    // The translation is each style's origin (f64); its points stay relative to it.
    assert_eq!((s.styles[0].origin, s.styles[1].origin), (glam::DVec3::new(-14.0, 0.0, 0.0), glam::DVec3::new(14.0, 0.0, 0.0)));
    assert!(mean_x(&s.styles[0].style.points).abs() < 5.0);
    assert_eq!(a.colors.as_ref().unwrap()[0], glam::Vec3::new(0.75, 0.6, 0.35));
    assert_eq!(b.colors.as_ref().unwrap()[0], glam::Vec3::new(0.25, 0.12, 0.06));
    assert!((b.transparency.as_ref().unwrap()[0] - 0.1).abs() < 1e-6);
    assert!(a.transparency.as_ref().is_none_or(|t| t[0] == 0.0));
    assert_eq!((s.styles[0].width, s.styles[1].width), (None, Some(2.0)));
    assert_eq!((s.styles[0].exponent, s.styles[1].exponent), (None, Some(40.0)));
    // The export path still merges them into one style, curly's strands after straight's.
    let merged = s.merged(std::path::Path::new("pair"));
    assert_eq!(merged.strands(), 70_000);
    assert_eq!(merged.colors.as_ref().unwrap()[merged.strand_offsets()[50_000]], glam::Vec3::new(0.25, 0.12, 0.06));
    // The point light becomes a direction from the hair towards it.
    let d = glam::Vec3::from(s.settings.light_direction);
    assert!(d.x > 0.0 && d.y > 0.0 && d.z < 0.0);
}

#[test]
fn rotations_turn_about_z_then_x_then_y() {
    let path = scratch("rotated.ron");
    let head_path = scenes_dir().join("../meshes/head.obj");
    let text = format!(
        "(hair: [(path: \"builtin:curly\"), (path: \"builtin:curly\", rotate_z: 90.0, rotate_x: 90.0, rotate_y: 90.0)], meshes: [(path: {:?}, rotate_x: 90.0)])",
        head_path.display().to_string()
    );
    std::fs::write(&path, text).unwrap();
    let s = scene::load(&path).unwrap();
    let (plain, turned) = (&s.styles[0].style.points, &s.styles[1].style.points);
    // Z then X then Y, each a quarter turn: (x, y, z) -> (-y, x, z) -> (-y, -z, x) -> (x, -z, y).
    for (p, q) in plain.iter().zip(turned).step_by(997) {
        let expected = glam::Vec3::new(p.x, -p.z, p.y);
        assert!((*q - expected).length() < 1e-3 * (1.0 + p.length()), "{p} turned to {q}, not {expected}");
    }
    // Meshes turn the same way, their normals with them.
    let head = vkhr::mesh::load(&head_path).unwrap();
    let (m, n) = (&s.meshes[0].mesh, &head);
    let i = n.positions.len() / 2;
    let expected = glam::Vec3::new(n.positions[i].x, -n.positions[i].z, n.positions[i].y);
    assert!((m.positions[i] - expected).length() < 1e-3, "{} against {expected}", m.positions[i]);
    assert_bad_scene("(hair: [(path: \"builtin:curly\", rotate_x: inf)])", "rotate_x must be a finite number");
}

#[test]
fn relative_paths_resolve_against_the_scene_file() {
    let dir = scratch("relative");
    std::fs::create_dir_all(&dir).unwrap();
    let (style, _) = vkhr::hair::load("builtin:curly").unwrap();
    vkhr::hair::yuksel::write_file(&style, &dir.join("curly.hair")).unwrap();
    let path = dir.join("scene.ron");
    std::fs::write(&path, r#"(hair: [(path: "curly.hair", scale: 2.0)], settings: (k_buffer: 8))"#).unwrap();
    let s = scene::load(&path).unwrap();
    assert_eq!(s.styles[0].style.strands(), style.strands());
    assert_eq!(s.styles[0].style.points[0], style.points[0] * 2.0);
    assert_eq!(s.settings.k_buffer, 8);
}

fn vkhr(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_vkhr")).args(args).env("VKHR_VALIDATE", "1").output().unwrap()
}

#[test]
fn the_command_line_overrides_the_scene() {
    let json = scratch("crowd.json");
    // A small crowd far enough away that every copy is raymarched (cheap on lavapipe).
    let crowd = scratch("small-crowd.ron");
    std::fs::write(
        &crowd,
        "(hair: [(path: \"builtin:curly\")], camera: (distance: Some(6.0)), \
         settings: (renderer: hybrid, instances: 9, lod_near: 0.5, lod_far: 1.0))",
    )
    .unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec![crowd.to_str().unwrap(), "--headless", "--width", "96", "--height", "64", "--stats", json.to_str().unwrap()];
        args.extend_from_slice(extra);
        let o = vkhr(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let stats: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        stats
    };
    let from_scene = run(&[]);
    assert_eq!(from_scene["settings"]["instances"], "9");
    assert_eq!(from_scene["renderer"], "hybrid");
    assert_eq!(from_scene["lod"]["levels"].as_array().unwrap().len(), 9);
    assert_eq!(from_scene["camera_distance"].as_f64().unwrap().round(), 6.0);
    let overridden = run(&["--set", "instances=4", "--renderer", "raymarch", "--camera-distance", "8"]);
    assert_eq!(overridden["settings"]["instances"], "4");
    assert_eq!(overridden["renderer"], "raymarch");
    assert_eq!(overridden["camera_distance"].as_f64().unwrap().round(), 8.0);
    assert_eq!(overridden["validation_errors"], 0);
}

/// Exit code 2 and one error line that names the scene and `what`.
fn assert_bad_scene(text: &str, what: &str) {
    let path = scratch(&format!("bad-{}.ron", what.replace(|c: char| !c.is_alphanumeric(), "_")));
    std::fs::write(&path, text).unwrap();
    let o = vkhr(&["--headless", path.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    let line = err.lines().find(|l| l.contains("error")).unwrap_or_else(|| panic!("no error line: {err}"));
    let name = Path::new(&path).file_name().unwrap().to_string_lossy().into_owned();
    assert!(line.contains(&name) && line.contains(what), "{line:?} lacks {name} or {what:?}");
    assert!(!err.contains("panicked"));
}

#[test]
fn bad_scenes_get_one_line_errors() {
    assert_bad_scene("(hair: [(path: \"builtin:curly\")", "line 1");
    assert_bad_scene("(hair: [(path: \"builtin:curly\", colour: 1)])", "colour");
    assert_bad_scene("(hair: [])", "no hair");
    assert_bad_scene("(hair: [(path: \"missing.hair\")])", "missing.hair");
    assert_bad_scene("(hair: [(path: \"builtin:curly\")], meshes: [(path: \"absent.obj\")])", "absent.obj");
    std::fs::write(scratch("broken.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap();
    assert_bad_scene("(hair: [(path: \"builtin:curly\")], meshes: [(path: \"broken.obj\")])", "broken.obj: line 3: `3`: position 3 does not exist");
    assert_bad_scene("(hair: [(path: \"builtin:curly\")], meshes: [(path: \"head.png\")])", "expected .obj");
    assert_bad_scene("(hair: [(path: \"builtin:curly\", material: (width: Some(0.0)))])", "material width");
    assert_bad_scene("(hair: [(path: \"builtin:curly\")], settings: (k_buffer: 0))", "k_buffer");
    assert_bad_scene("(hair: [(path: \"builtin:curly\", scale: -1.0)])", "scale");
    assert_bad_scene("(hair: [(path: \"builtin:curly\", material: (strand_ratio: Some(0.0)))])", "material strand_ratio must be above 0");
    assert_bad_scene("(hair: [(path: \"builtin:curly\")], camera: (look_at: Some((1e300, 0.0, 0.0))))", "camera.look_at");
}

#[test]
fn an_entrys_strand_ratio_keeps_that_share_of_its_strands() {
    let path = scratch("ratio.ron");
    std::fs::write(&path, "(hair: [(path: \"builtin:curly\", material: (strand_ratio: Some(0.25))), (path: \"builtin:curly\", translate: (40.0, 0.0, 0.0))])").unwrap();
    let content = vkhr::input::load_input(path.to_str().unwrap()).unwrap().prepare();
    let all = content.styles[1].hair.strands;
    assert_eq!(content.styles[0].hair.strands, (all as f64 * 0.25).round() as usize);
}

#[test]
fn an_entrys_width_draws_and_shadows_as_the_same_strand_width_does() {
    // A scene entry's own width stands in for `strand_width` everywhere, the ADSM density
    // estimated from the strands' width included: before, that one took `strand_width` and the
    // scene's frame differed from the setting's in 1,096 of 57,600 pixels.
    let path = scratch("width.ron");
    std::fs::write(&path, "(hair: [(path: \"builtin:curly\", material: (width: Some(3.0)))])").unwrap();
    let frame = |args: &[&str], name: &str| {
        let png = scratch(name);
        let mut all = args.to_vec();
        all.extend_from_slice(&["--headless", "--width", "320", "--height", "180", "--screenshot", png.to_str().unwrap()]);
        let o = vkhr(&all);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        image::open(&png).unwrap().to_rgba8().into_raw()
    };
    let from_scene = frame(&[path.to_str().unwrap()], "width-scene.png");
    let from_setting = frame(&["builtin:curly", "--set", "strand_width=3"], "width-setting.png");
    let thin = frame(&["builtin:curly"], "width-thin.png");
    let differing = |a: &[u8], b: &[u8]| a.chunks_exact(4).zip(b.chunks_exact(4)).filter(|(p, q)| p != q).count();
    assert_eq!(differing(&from_scene, &from_setting), 0, "the entry's width 3 against strand_width=3");
    assert!(differing(&from_scene, &thin) > 1000, "width 3 draws like width 1");
}

#[test]
fn bad_transforms_name_the_scene_the_entry_and_the_problem() {
    let curly = "(path: \"builtin:curly\")";
    assert_bad_scene(
        &format!("(hair: [{curly}, (path: \"builtin:curly\", translate: (NaN, 0.0, 0.0))])"),
        "hair[1] builtin:curly: translate must be finite and within ±1e15, got (NaN, 0, 0)",
    );
    assert_bad_scene("(hair: [(path: \"builtin:curly\", translate: (0.0, 1e16, 0.0))])", "hair[0] builtin:curly: translate must be finite");
    assert_bad_scene("(hair: [(path: \"builtin:curly\", rotate_y: NaN)])", "hair[0] builtin:curly: rotate_y must be a finite number");
    assert_bad_scene("(hair: [(path: \"builtin:curly\", scale: inf)])", "hair[0] builtin:curly: scale must be a positive number");
    // Finite transforms whose result overflows, or is too small to draw.
    assert_bad_scene("(hair: [(path: \"builtin:curly\", scale: 1e30)])", "hair[0] builtin:curly: points reach 2.26e31, beyond the limit of ±1e15 (translate (0, 0, 0), rotate_y 0, scale 1e30)");
    assert_bad_scene("(hair: [(path: \"builtin:curly\", translate: (1e15, 0.0, 0.0), scale: 10.0)])", "beyond the limit of ±1e15");
    assert_bad_scene("(hair: [(path: \"builtin:curly\", scale: 1e-30)])", "hair[0] builtin:curly: the hair spans only 3.37e-29 units, less than 1e-5: too small to draw");
    // Meshes: an absurd vertex in the file, or a transform that overflows.
    std::fs::write(scratch("absurd.obj"), "v 0 0 0\nv 1e38 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    assert_bad_scene(&format!("(hair: [{curly}], meshes: [(path: \"absurd.obj\")])"), "absurd.obj: line 2: `1e38` is beyond the limit of ±1e15");
    std::fs::write(scratch("triangle.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    assert_bad_scene(&format!("(hair: [{curly}], meshes: [(path: \"triangle.obj\", scale: 1e30)])"), "meshes[0] triangle.obj: positions reach 1e30");
    assert_bad_scene(&format!("(hair: [{curly}], meshes: [(path: \"triangle.obj\", translate: (0.0, 0.0, NaN))])"), "meshes[0] triangle.obj: translate must be finite");
}

#[test]
fn the_scene_camera_and_lights_are_named_as_the_scene_names_them() {
    let curly = "(path: \"builtin:curly\")";
    let path = scratch("camera-distance.ron");
    std::fs::write(&path, format!("(hair: [{curly}], camera: (distance: Some(0.0)))")).unwrap();
    let o = vkhr(&["--headless", path.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(!err.contains("--camera-distance"), "{err}");
    assert_bad_scene(&format!("(hair: [{curly}], camera: (distance: Some(0.0)))"), "camera.distance: must lie between 0.001 and 100000 radii, got 0");
    assert_bad_scene(&format!("(hair: [{curly}], camera: (fov: Some(0.0)))"), "camera.fov: must lie between 1 and 179, got 0");
    assert_bad_scene(&format!("(hair: [{curly}], camera: (pitch: Some(90.0)))"), "camera.pitch: must lie between -89 and 89, got 90");
    assert_bad_scene(
        &format!("(hair: [{curly}], lights: [Directional(direction: (0.0, 0.0, 0.0), intensity: (1.0, 1.0, 1.0))])"),
        "lights[0].direction: must not be the zero vector",
    );
    assert_bad_scene(&format!("(hair: [{curly}], settings: (ao_radius: 300.0))"), "setting ao_radius: must be greater than 0 and at most 10, got 300");
}

/// A scene's settings and the command line are checked as a whole once: a scene whose
/// `lod_near` only fits with the command line's `lod_far` loads.
#[test]
fn scene_settings_and_the_command_line_are_checked_together() {
    use clap::Parser;
    let path = scratch("near-lod.ron");
    std::fs::write(&path, "(hair: [(path: \"builtin:curly\")], settings: (lod_near: 20.0))").unwrap();
    let loaded = vkhr::input::load_input(path.to_str().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    let draft = loaded.scene.unwrap().settings;
    assert_eq!(draft.lod_near, 20.0);
    let cli = |args: &[&str]| vkhr::cli::Cli::try_parse_from(std::iter::once("vkhr").chain(args.iter().copied())).unwrap();
    let settings = vkhr::input::settings_over(draft.clone(), &cli(&["--set", "lod_far=30"])).unwrap();
    assert_eq!((settings.lod_near, settings.lod_far), (20.0, 30.0));
    let e = vkhr::input::settings_over(draft, &cli(&[])).unwrap_err();
    assert_eq!(e.to_string(), "setting lod_near: must be less than lod_far (16), got 20");
    // The program names the scene when the scene alone is at fault.
    let out = scratch("near-lod.hair");
    let o = vkhr(&[path.to_str().unwrap(), "--export", out.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("near-lod.ron: setting lod_near: must be less than lod_far (16), got 20"), "{err}");
    let o = vkhr(&[path.to_str().unwrap(), "--set", "lod_far=30", "--export", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// The same hair at the origin, far from it and scaled down renders the same: the renderer
/// works relative to the content's centre (kept in f64), so neither precision nor the volume
/// depends on where the hair is. `--export` still writes absolute positions.
#[test]
fn hair_far_from_the_origin_renders_as_at_the_origin() {
    let json = scratch("placed.json");
    let render = |name: &str, translate: &str, scale: &str| {
        let path = scratch(&format!("placed-{name}.ron"));
        std::fs::write(&path, format!("(hair: [(path: \"builtin:curly\", translate: ({translate}), scale: {scale})])")).unwrap();
        let o = vkhr(&[
            path.to_str().unwrap(), "--headless", "--renderer", "raymarch", "--width", "96", "--height", "64", "--stats",
            json.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{name}: {}", String::from_utf8_lossy(&o.stderr));
        let stats: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        (stats["hair_pixels"].as_u64().unwrap(), stats["volume"]["bytes"].as_u64().unwrap(), stats["volume"]["resolution"].clone(), path)
    };
    let (pixels, bytes, resolution, _) = render("origin", "0.0, 0.0, 0.0", "1.0");
    assert!(pixels > 200, "only {pixels} hair pixels at the origin");
    for (name, translate, scale) in [("small", "0.0, 0.0, 0.0", "1e-3"), ("far", "1e7, 1e7, 1e7", "1e-3"), ("farther", "-3e12, 0.0, 5e11", "1.0")] {
        let (p, b, r, path) = render(name, translate, scale);
        assert!((p as f64 - pixels as f64).abs() <= pixels as f64 * 0.01, "{name}: {p} hair pixels, {pixels} at the origin");
        assert_eq!((b, &r), (bytes, &resolution), "{name}: volume");
        if name == "far" {
            let out = scratch("placed-far.hair");
            let o = vkhr(&[path.to_str().unwrap(), "--export", out.to_str().unwrap()]);
            assert!(o.status.success());
            let (back, _) = vkhr::hair::load(out.to_str().unwrap()).unwrap();
            let mean = back.points.iter().map(|p| p.as_dvec3()).sum::<glam::DVec3>() / back.points.len() as f64;
            assert!((mean - glam::DVec3::splat(1e7)).abs().max_element() < 1.0, "exported around {mean}");
        }
    }
}

/// The loader the command line and the viewer's drag and drop share: a scene and a plain
/// hair file both load through it, a bad file gives a one-line error naming it.
#[test]
fn load_input_takes_scenes_hair_files_and_reports_bad_ones() {
    let ron = scenes_dir().join("curly.ron");
    let loaded = vkhr::input::load_input(ron.to_str().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    assert!(loaded.strands() > 0);
    assert!(loaded.scene.is_some(), "a .ron input brings scene settings");

    let (style, _) = vkhr::hair::load("builtin:curly").unwrap();
    let hair = scratch("dropped.hair");
    vkhr::hair::yuksel::write_file(&style, &hair).unwrap();
    let loaded = vkhr::input::load_input(hair.to_str().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.strands(), style.strands());
    assert_eq!(loaded.styles.len(), 1);
    assert!(loaded.scene.is_none());

    let bad = scratch("garbage.hair");
    std::fs::write(&bad, b"not a hair file at all").unwrap();
    let error = vkhr::input::load_input(bad.to_str().unwrap()).unwrap_err().to_string();
    assert!(error.contains("garbage.hair"), "{error}");
    assert_eq!(error.lines().count(), 1, "{error}");

    let missing = scratch("missing.tfx");
    let error = vkhr::input::load_input(missing.to_str().unwrap()).unwrap_err().to_string();
    assert!(error.contains("missing.tfx") && error.lines().count() == 1, "{error}");
}
