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
fn a_view_whose_linked_list_cannot_fit_is_refused_before_rendering() {
    // Before: exit 1 after 33 s at 1.7 GB (102M fragments against lavapipe's 89.5M).
    assert_refused(
        &["builtin:curly", "--headless", "--width", "256", "--height", "256", "--set", "strand_width=64"],
        &["--width 256 --height 256", "strand_width", "fragments"],
    );
}

#[test]
fn a_volume_beyond_one_allocation_is_refused_before_rendering() {
    assert_refused(&["builtin:curly", "--headless", "--renderer", "raymarch", "--set", "volume_resolution=1024"], &["volume_resolution", "GB"]);
}

#[test]
fn a_view_beyond_the_image_limit_is_refused() {
    assert_refused(&["builtin:straight", "--headless", "--width", "16384", "--height", "16384", "--set", "transparency=off"], &["--width 16384 --height 16384"]);
}
