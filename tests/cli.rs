//! The command line as a user meets it: flags, exit codes, one-line errors, outputs.

mod common;

use std::path::PathBuf;
use std::process::{Command, Output};

fn vkhr(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vkhr"))
        .args(args)
        .env("VKHR_VALIDATE", "1")
        .output()
        .expect("run vkhr")
}

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli");
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Exit code 2, and an error that is one line naming `what`.
fn assert_user_error(o: &Output, what: &str) {
    assert_eq!(o.status.code(), Some(2), "stderr: {}", stderr(o));
    let err = stderr(o);
    let line = err.lines().find(|l| l.contains("error")).unwrap_or_else(|| panic!("no error line in {err:?}"));
    assert!(line.contains(what), "{line:?} does not name {what:?}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn help_lists_every_flag_and_setting_with_defaults() {
    let o = vkhr(&["--help"]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    for flag in [
        "--headless", "--screenshot", "--frames", "--width", "--height", "--renderer", "--camera-distance", "--set",
        "--stats", "--export", "--validate", "--gpu",
    ] {
        assert!(text.contains(flag), "--help lacks {flag}");
    }
    for info in vkhr::settings::RenderSettings::table() {
        let (name, default) = (info.name, &info.default);
        let line = text.lines().find(|l| l.trim_start().starts_with(name)).unwrap_or_else(|| panic!("--help lacks {name}"));
        assert!(line.contains(&format!("default {default}")), "{line:?} does not show the default {default}");
        // The range is in the help too.
        if let Some(b) = info.bounds {
            assert!(line.contains(&b.short()), "{line:?} does not show the range {}", b.short());
        }
    }
    assert!(text.contains("builtin:straight"));
}

#[test]
fn bad_input_is_a_one_line_error_with_exit_code_2() {
    let bad = scratch("bad.hair");
    std::fs::write(&bad, b"HAIR\x01\x00").unwrap();
    assert_user_error(&vkhr(&["--headless", bad.to_str().unwrap()]), "bad.hair");
    assert_user_error(&vkhr(&["--headless", "/nonexistent/x.tfx"]), "x.tfx");
    assert_user_error(&vkhr(&["--headless", "builtin:nope"]), "builtin:nope");
    assert_user_error(&vkhr(&["--headless", "--set", "nonsense=1"]), "nonsense");
    assert_user_error(&vkhr(&["--headless", "--set", "fov=abc"]), "fov");
    assert_user_error(&vkhr(&["--headless", "--renderer", "sideways"]), "sideways");
    assert_user_error(&vkhr(&["--headless", "scene.ron"]), "scene.ron");
    assert_user_error(&vkhr(&["--headless", "--gpu", "no-such-gpu-name"]), "no-such-gpu-name");
    assert_eq!(vkhr(&["--width", "0"]).status.code(), Some(2));
}

#[test]
fn screenshot_and_stats_describe_the_frame() {
    let png = scratch("shot.png");
    let json = scratch("stats.json");
    let o = vkhr(&[
        "--headless", "--validate", "builtin:curly", "--width", "200", "--height", "120", "--frames", "2",
        "--screenshot", png.to_str().unwrap(), "--stats", json.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&png).unwrap().to_rgba8();
    assert_eq!(img.dimensions(), (200, 120));
    let stats: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    for key in ["device", "strands", "segments", "width", "height", "frame_ms", "passes", "memory", "hair_pixels", "validation_errors"] {
        assert!(stats.get(key).is_some(), "stats lack {key}");
    }
    assert_eq!(stats["validation_errors"], 0);
    assert_eq!(stats["width"], 200);
    let passes = stats["passes"].as_object().unwrap();
    assert!(passes.contains_key("strands") && passes.contains_key("composite"));
    let sum: f64 = passes.values().map(|v| v.as_f64().unwrap()).sum();
    assert!((sum - stats["frame_ms"].as_f64().unwrap()).abs() < 1e-6);
    assert!(stats["frame_ms"].as_f64().unwrap() > 0.0);
    // The PNG shows what the stats count: pixels that differ from the background.
    let bg = [20u8, 20, 23];
    let hair = img.pixels().filter(|p| p.0[..3] != bg).count() as u64;
    let counted = stats["hair_pixels"].as_u64().unwrap();
    assert!(hair <= counted && hair * 100 >= counted * 97, "{hair} visible vs {counted} counted");
    assert_eq!(stats["ppll"]["dropped"], 0);
    assert!(stats["ppll"]["fragments"].as_u64().unwrap() > 0);
    assert!(stats["memory"]["hair_positions"].as_u64().unwrap() > 0);
}

#[test]
fn export_writes_hair_that_loads_back_with_every_strand() {
    let out = scratch("ponytail.hair");
    let project = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/assets/tressfx/ponytail/ponytail.tfxproj");
    let o = vkhr(&[project.to_str().unwrap(), "--export", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (original, _) = vkhr::hair::load(project.to_str().unwrap()).unwrap();
    let (back, _) = vkhr::hair::load(out.to_str().unwrap()).unwrap();
    assert_eq!(back.strands(), 24_665);
    assert_eq!(back.points, original.points);
}

#[test]
fn readme_documents_every_flag_and_setting() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let help = String::from_utf8_lossy(&vkhr(&["--help"]).stdout).into_owned();
    for flag in help.split_whitespace().filter(|w| w.starts_with("--")) {
        let flag = flag.trim_end_matches(|c: char| !c.is_ascii_alphanumeric() && c != '-');
        assert!(readme.contains(&format!("`{flag}")), "README does not document {flag}");
    }
    let defaults = vkhr::settings::RenderSettings::default();
    for name in vkhr::settings::RenderSettings::names() {
        assert!(readme.contains(&format!("| `{name}` |")), "README's settings table lacks {name}");
        // Its row: name | values | default | meaning (`\|` is a pipe inside a cell).
        let row = readme.lines().find(|l| l.starts_with(&format!("| `{name}` |"))).unwrap().replace("\\|", "\u{1}");
        let cells: Vec<&str> = row.split('|').map(str::trim).collect();
        let documented = cells[3].trim_matches('`');
        let actual = defaults.get(name).unwrap();
        assert_eq!(documented, actual, "README's default of {name}");
    }
}

/// Exit code 2 and exactly one line on stderr, `vkhr: error: ...`, naming each of `what`.
fn assert_one_line_usage_error(args: &[&str], what: &[&str]) {
    let o = vkhr(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{args:?} printed {err:?}");
    assert!(err.starts_with("vkhr: error: "), "{err:?}");
    for w in what {
        assert!(err.contains(w), "{args:?}: {err:?} does not name {w:?}");
    }
    assert!(o.stdout.is_empty(), "{args:?} printed on stdout");
}

#[test]
fn usage_errors_are_one_line_naming_the_flag() {
    assert_one_line_usage_error(&["--width", "0"], &["--width", "1..=16384"]);
    assert_one_line_usage_error(&["--frames", "0"], &["--frames", "1..=100000"]);
    assert_one_line_usage_error(&["--height", "many"], &["--height", "many"]);
    assert_one_line_usage_error(&["--bogus"], &["--bogus"]);
    assert_one_line_usage_error(&["builtin:curly", "--width"], &["--width", "value is required"]);
    // Negative numbers reach the range check instead of reading as an unknown flag.
    assert_one_line_usage_error(&["--camera-distance", "-1"], &["--camera-distance", "between 0.001 and 100000"]);
    assert_one_line_usage_error(&["--camera-distance", "1e-30"], &["--camera-distance", "between 0.001 and 100000"]);
    assert_one_line_usage_error(&["--camera-distance", "1e6"], &["--camera-distance", "between 0.001 and 100000"]);
    assert_one_line_usage_error(&["--camera-distance", "NaN"], &["--camera-distance", "finite"]);
    // clap's own help and version, exit 0.
    let help = vkhr(&["--help"]);
    assert_eq!(help.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&help.stdout).contains("Usage: vkhr"));
    let version = vkhr(&["--version"]);
    assert_eq!(version.status.code(), Some(0));
    assert_eq!(String::from_utf8_lossy(&version.stdout).trim(), format!("vkhr {}", env!("CARGO_PKG_VERSION")));
}

#[test]
fn each_setting_error_names_that_setting_and_its_range() {
    for (assignment, message) in [
        ("ao_radius=300", "setting ao_radius: must be greater than 0 and at most 10, got 300"),
        ("animation_amplitude=2", "setting animation_amplitude: must lie between 0 and 1, got 2"),
        ("thickness_scale=0", "setting thickness_scale: must be greater than 0 and at most 1000, got 0"),
        ("hair_alpha=2", "setting hair_alpha: must lie between 0 and 1, got 2"),
        ("shadow_density=-1", "setting shadow_density: must be auto or lie between 0 and 1000, got -1"),
    ] {
        assert_one_line_usage_error(&["--headless", "--set", assignment], &[message]);
    }
}

/// `--export` stops before any rendering: a cheap way to see that the settings were accepted.
fn exports(args: &[&str]) -> Output {
    let out = scratch("settings-order.hair");
    let mut all = vec!["builtin:curly", "--export", out.to_str().unwrap()];
    all.extend_from_slice(args);
    vkhr(&all)
}

#[test]
fn the_order_of_set_does_not_matter() {
    for args in [["--set", "lod_near=10", "--set", "lod_far=20"], ["--set", "lod_far=20", "--set", "lod_near=10"]] {
        let o = exports(&args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    }
    // The rule between the two still holds on the result, whichever came first.
    for args in [["--set", "lod_near=10", "--set", "lod_far=5"], ["--set", "lod_far=5", "--set", "lod_near=10"]] {
        let o = exports(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert_eq!(stderr(&o).trim(), "vkhr: error: setting lod_near: must be less than lod_far (5), got 10");
    }
}

/// A `.hair` file of `style`, and the `--stats` of rendering it with `args`.
fn stats_of(name: &str, style: &vkhr::hair::HairStyle, args: &[&str]) -> (serde_json::Value, String) {
    let hair = scratch(&format!("{name}.hair"));
    vkhr::hair::yuksel::write_file(style, &hair).unwrap();
    let json = scratch(&format!("{name}-{}.json", args.join("").replace(|c: char| !c.is_alphanumeric(), "")));
    let mut all = vec!["--headless", hair.to_str().unwrap(), "--width", "96", "--height", "64", "--stats", json.to_str().unwrap()];
    all.extend_from_slice(args);
    let o = vkhr(&all);
    assert!(o.status.success(), "{}", stderr(&o));
    let stats = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    (stats, stderr(&o))
}

/// Every strand of `style` collapsed onto its root: all segments of zero length.
fn collapsed(style: &vkhr::hair::HairStyle) -> vkhr::hair::HairStyle {
    let mut out = style.clone();
    for w in style.strand_offsets().windows(2) {
        let root = style.points[w[0]];
        out.points[w[0]..w[1]].iter_mut().for_each(|p| *p = root);
    }
    out
}

#[test]
fn zero_length_strands_draw_nothing_on_either_path_and_say_so() {
    let patch = common::patch_style(glam::Vec3::ZERO, 12, 0.6, 8.0, 6, glam::Vec3::new(0.6, 0.4, 0.2));
    // All zero length: both renderers draw nothing, and the user is told (stderr and stats).
    let zero = collapsed(&patch);
    for renderer in ["raster", "raymarch"] {
        let (stats, err) = stats_of("all-zero", &zero, &["--renderer", renderer]);
        assert_eq!(stats["hair_pixels"], 0, "{renderer}");
        assert_eq!(stats["segments"], 0, "{renderer}");
        assert!(err.contains("warning") && err.contains("all 864 segments have zero length"), "{err}");
        let notes = stats["load"]["notes"].as_array().unwrap();
        assert!(notes.iter().any(|n| n.as_str().unwrap().contains("zero length")), "{notes:?}");
    }
    // Mixed: zero-length strands at the roots of real ones (inside the same bounds) change
    // nothing on either path; the stats count the real segments only.
    let mut mixed = patch.clone();
    mixed.strand_segments.extend(&zero.strand_segments);
    mixed.points.extend(&zero.points);
    mixed.colors.as_mut().unwrap().extend(zero.colors.as_ref().unwrap());
    for renderer in ["raster", "raymarch"] {
        let (clean, _) = stats_of("patch", &patch, &["--renderer", renderer]);
        let (with_zero, err) = stats_of("mixed", &mixed, &["--renderer", renderer]);
        assert!(clean["hair_pixels"].as_u64().unwrap() > 100, "{renderer}: the patch is not on screen");
        assert_eq!(with_zero["hair_pixels"], clean["hair_pixels"], "{renderer}");
        assert_eq!(with_zero["segments"], clean["segments"], "{renderer}");
        assert!(!err.contains("warning"), "{err}");
        let notes = with_zero["load"]["notes"].as_array().unwrap();
        assert!(notes.iter().any(|n| n.as_str().unwrap().contains("864 of 1728 segments have zero length")), "{notes:?}");
    }
}
