//! Shader hot reload (R in the viewer) without a window: `gpu::shaders::reload_from` compiles
//! a copy of `shaders/`, renderers built afterwards use it, a GLSL error leaves the previous
//! table in effect. The override table is process-wide: everything runs in ONE test function
//! (this file is its own test binary) and the table is cleared at the end.

mod common;

use std::path::{Path, PathBuf};
use vkhr::gpu::shaders;
use vkhr::settings::RenderSettings;

fn copy_dir(from: &Path, to: &Path) -> usize {
    std::fs::create_dir_all(to).unwrap();
    let mut stages = 0;
    for entry in std::fs::read_dir(from).unwrap() {
        let path = entry.unwrap().path();
        let target = to.join(path.file_name().unwrap());
        if path.is_dir() {
            stages += copy_dir(&path, &target);
        } else {
            std::fs::copy(&path, &target).unwrap();
            let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
            stages += ["vert", "frag", "comp", "geom"].contains(&ext) as usize;
        }
    }
    stages
}

fn image(settings: &RenderSettings) -> Vec<u8> {
    let (style, _) = vkhr::hair::load("builtin:curly").unwrap();
    // common::render fails on any validation error.
    common::render(&style, settings, 96, 64).pixels
}

#[test]
fn reload_installs_only_shaders_that_all_compile() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("hot_reload_shaders");
    let _ = std::fs::remove_dir_all(&dir);
    let stages = copy_dir(&Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders"), &dir);
    assert_eq!(stages, shaders::embedded_count());
    let settings = RenderSettings::default();
    let embedded = image(&settings);

    // An unchanged copy: every stage compiles, the renderer is the same.
    assert_eq!(shaders::reload_from(&dir), Ok(stages));
    let reloaded = image(&settings);
    assert_eq!(reloaded, embedded, "the same sources give the same image");

    // A GLSL error: Err naming file and line, the table stays.
    let composite = dir.join("composite/composite.comp");
    let source = std::fs::read_to_string(&composite).unwrap();
    std::fs::write(&composite, format!("{source}\nsyntax error\n")).unwrap();
    let error = shaders::reload_from(&dir).unwrap_err();
    eprintln!("reload error as shown:\n{error}");
    assert!(error.contains("composite.comp:"), "{error}");
    let line = error.split("composite.comp:").nth(1).unwrap().split(':').next().unwrap();
    assert!(line.trim().parse::<u32>().is_ok(), "no line number in {error}");
    assert!(error.contains("error"), "{error}");
    assert!(error.lines().count() <= 5, "{error}");
    assert_eq!(image(&settings), embedded, "a failed reload keeps the previous shaders");

    // A visible change: every pixel the composite writes pure green. Without meshes it
    // writes the hair's screen rect (the rest is cleared to the background): every pixel of
    // the hair turns green, every other one is green or the background.
    let background = embedded[..4].to_vec();
    assert!(embedded.chunks_exact(4).filter(|p| *p != background.as_slice()).count() > 100, "the hair should show");
    let green_over_the_hair = |image: &[u8]| {
        let hair_green = image.chunks_exact(4).zip(embedded.chunks_exact(4)).all(|(p, e)| e == background.as_slice() || p == [0, 255, 0, 255]);
        let rest = image.chunks_exact(4).all(|p| p == [0, 255, 0, 255] || p == background.as_slice());
        hair_green && rest
    };
    let green = source.replace(
        "imageStore(output_image, p, vec4(linear_to_srgb(color), 1.0));",
        "imageStore(output_image, p, vec4(0.0, 1.0, 0.0, 1.0));",
    );
    assert_ne!(green, source, "composite.comp changed: update this test");
    std::fs::write(&composite, green).unwrap();
    assert_eq!(shaders::reload_from(&dir), Ok(stages));
    let changed = image(&settings);
    assert_ne!(changed, embedded);
    assert!(green_over_the_hair(&changed), "not all green");

    // A table replaced after a snapshot comes back with `restore_overrides` (what the viewer
    // does when the stages compile but the renderer cannot be rebuilt from them).
    let green_table = shaders::snapshot_overrides();
    std::fs::write(&composite, &source).unwrap();
    assert_eq!(shaders::reload_from(&dir), Ok(stages));
    assert_eq!(image(&settings), embedded);
    shaders::restore_overrides(green_table);
    assert!(green_over_the_hair(&image(&settings)), "the snapshot was not restored");

    // Back to the embedded SPIR-V.
    shaders::clear_overrides();
    assert_eq!(image(&settings), embedded);
    let _ = std::fs::remove_dir_all(&dir);
}
