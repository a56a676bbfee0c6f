//! Every limit known before the work starts: a request the device cannot hold is refused up
//! front with exit code 2 and one line naming the setting, what it needs and the limit.

use std::process::Command;
use std::time::{Duration, Instant};

fn vkhr(args: &[&str]) -> (i32, String, Duration) {
    let start = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_vkhr")).args(args).output().expect("run vkhr");
    (out.status.code().unwrap_or(-1), String::from_utf8_lossy(&out.stderr).into_owned(), start.elapsed())
}

fn assert_refused(args: &[&str], names: &[&str]) {
    let (code, stderr, took) = vkhr(args);
    assert_eq!(code, 2, "{args:?}: exit {code}, stderr: {stderr}");
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{args:?}: not one line: {stderr}");
    for name in names {
        assert!(lines[0].contains(name), "{args:?}: the line does not name {name:?}: {}", lines[0]);
    }
    assert!(lines[0].contains("at most") || lines[0].contains(" has "), "{args:?}: no device limit named: {}", lines[0]);
    // Refused before any frame: seconds, not the minute the frame would have taken.
    assert!(took < Duration::from_secs(30), "{args:?}: took {took:?}");
}

#[test]
fn a_view_beyond_the_device_memory_is_refused_before_rendering() {
    // Before: exit 1 after 57 s at 3.7 GB resident.
    assert_refused(&["builtin:curly", "--headless", "--width", "8192", "--height", "8192"], &["--width 8192 --height 8192"]);
}

#[test]
fn a_view_whose_linked_list_exceeds_the_device_renders_in_tiles_and_matches_one_pass() {
    // Before: refused (and before that, exit 1 after 33 s). Now the frame is cut into bands of
    // rows that each fit the largest pool. The device's pool is capped with the test hook so
    // that a small view needs several tiles.
    use vkhr::render::{camera::Camera, Renderer, Submission};
    let (style, _) = vkhr::hair::load("builtin:curly").unwrap();
    let prepared = vkhr::hair::prepare::prepare(&style);
    // Every strand: the linked list must outgrow a quarter of the pool.
    let mut settings = vkhr::settings::RenderSettings::default();
    settings.apply("strand_lod=off").unwrap();
    let (w, h) = (160, 120);
    let (center, radius) = vkhr::render::framing_sphere(&prepared, &settings);
    let camera = Camera::framing(center, radius, None, &settings, w as f32 / h as f32);
    let frame = |cap: Option<u64>| {
        let ctx = vkhr::gpu::GpuContext::new(&vkhr::gpu::ContextOptions { validate: true, ..Default::default() }).unwrap();
        let ctx = std::sync::Arc::new(ctx);
        ctx.shared.cap_pool_bytes(cap);
        let mut renderer = Renderer::new(ctx.clone(), &prepared, &style.shading, &settings, &camera, w, h).unwrap();
        let out = renderer.render(&settings, &camera, Submission::PerPass, true).unwrap();
        drop(renderer);
        assert_eq!(ctx.validation_errors(), 0);
        out
    };
    let whole = frame(None);
    let one = whole.ppll.unwrap();
    assert_eq!(one.tiles, 1);
    // A pool a quarter of the view's need: at least four bands.
    let cap_nodes = (one.fragments / 4).max(1 << 16);
    assert!(cap_nodes * 3 < one.fragments, "the view is too small to need tiles: {one:?}");
    let tiled = frame(Some(cap_nodes * vkhr::render::ppll::NODE_BYTES));
    let t = tiled.ppll.unwrap();
    assert!(t.tiles >= 4, "{t:?}");
    assert!(t.capacity <= cap_nodes, "{t:?}");
    assert_eq!(t.dropped, 0);
    assert!(tiled.pixels == whole.pixels, "the tiled frame differs from the one-pass frame");
    eprintln!("{} tiles: {:.1} ms GPU against {:.1} ms in one pass ({} fragments)", t.tiles, tiled.frame_ms, whole.frame_ms, one.fragments);
}

#[test]
fn a_volume_beyond_one_allocation_is_refused_before_rendering() {
    assert_refused(&["builtin:curly", "--headless", "--renderer", "raymarch", "--set", "volume_resolution=1024"], &["volume_resolution", "GB"]);
}

#[test]
fn a_view_beyond_the_image_limit_is_refused() {
    assert_refused(&["builtin:straight", "--headless", "--width", "16384", "--height", "16384", "--set", "transparency=off"], &["--width 16384 --height 16384"]);
}
