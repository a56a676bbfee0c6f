//! The viewer end to end on Wayland: a headless compositor from Debian's packages (sway's
//! headless backend with the pixman renderer: no GPU, DRM, seat or input device), keys sent
//! through the compositor with wtype (the virtual-keyboard protocol, which Weston's headless
//! backend lacks): R (with no shader folder: a message, the built-in shaders go on), S, Q: a
//! screenshot, a clean exit (0) with no validation error. sway and
//! wtype are required (scripts/setup.sh installs them): without them this test fails.

mod common;

use common::processes::{require, Reaper, RemoveOnDrop};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const BACKGROUND: [u8; 3] = [20, 20, 23];

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_default()
}

fn is_root() -> bool {
    Command::new("id").arg("-u").output().is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

/// Wait (60 s at most) until `check` holds; `what` and `log` explain a timeout.
fn wait_until(what: &str, mut check: impl FnMut() -> bool, log: impl Fn() -> String) {
    let deadline = Instant::now() + Duration::from_secs(60);
    while !check() {
        assert!(Instant::now() < deadline, "{what}: not within 60 s\n{}", log());
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Is there a focused window of process `pid` in sway's tree?
fn find_focused(node: &serde_json::Value, pid: u64) -> bool {
    if node["pid"].as_u64() == Some(pid) && node["focused"].as_bool() == Some(true) {
        return true;
    }
    ["nodes", "floating_nodes"].iter().any(|k| node[*k].as_array().is_some_and(|children| children.iter().any(|c| find_focused(c, pid))))
}

#[test]
fn viewer_on_a_headless_wayland_compositor_takes_a_screenshot_with_s_and_quits_with_q() {
    require("sway", "apt-get install sway wtype");
    require("wtype", "apt-get install sway wtype");
    // The runtime folder holds the sockets: short (a socket path has at most 107 bytes) and private.
    let runtime = std::env::temp_dir().join(format!("vkhr-wl-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&runtime);
    std::fs::create_dir_all(&runtime).unwrap();
    let _remove = RemoveOnDrop(runtime.clone());
    let mut reaper = Reaper(Vec::new());
    let config = runtime.join("sway.conf");
    std::fs::write(&config, "output HEADLESS-1 resolution 640x400\nxwayland disable\ndefault_border none\n").unwrap();
    let mut sway = Command::new("sway");
    if is_root() {
        // sway refuses to run as root: run it as nobody, who must own its folder.
        let ok = Command::new("chown").args(["65534:65534"]).arg(&runtime).arg(&config).status().is_ok_and(|s| s.success());
        assert!(ok, "chown of the compositor's runtime folder failed");
        sway = Command::new("setpriv");
        sway.args(["--reuid=65534", "--regid=65534", "--clear-groups", "sway"]);
    }
    Command::new("chmod").arg("700").arg(&runtime).status().unwrap();
    let log_dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("wayland-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&log_dir);
    std::fs::create_dir_all(&log_dir).unwrap();
    let sway_log = log_dir.join("sway.txt");
    let child = sway
        .arg("-c")
        .arg(&config)
        .env_clear()
        .env("PATH", "/usr/bin:/bin")
        .env("HOME", &runtime)
        .env("XDG_RUNTIME_DIR", &runtime)
        .env("WLR_BACKENDS", "headless")
        .env("WLR_RENDERER", "pixman")
        .env("WLR_LIBINPUT_NO_DEVICES", "1")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(&sway_log).unwrap())
        .spawn()
        .expect("start sway");
    reaper.0.push(child);
    // sway takes the first free name from wayland-1; in a fresh folder, wayland-1.
    let socket = runtime.join("wayland-1");
    let ipc = || std::fs::read_dir(&runtime).ok()?.flatten().map(|e| e.path()).find(|p| p.to_string_lossy().contains("sway-ipc."));
    wait_until("the compositor's sockets", || socket.exists() && ipc().is_some(), || read(&sway_log));
    let ipc = ipc().unwrap();
    let client_env = |c: &mut Command| {
        c.env("XDG_RUNTIME_DIR", &runtime).env("WAYLAND_DISPLAY", "wayland-1").env("SWAYSOCK", &ipc).env_remove("DISPLAY");
    };
    // A virtual keyboard held from the start: the seat has a keyboard before the viewer binds
    // it, so later key presses are not lost while a new keyboard is announced.
    let mut holder = Command::new("wtype");
    client_env(&mut holder);
    reaper.0.push(holder.args(["-s", "600000"]).stdin(Stdio::null()).spawn().expect("start wtype"));

    let dir = log_dir.join("cwd");
    std::fs::create_dir_all(&dir).unwrap();
    let mut vkhr = Command::new(env!("CARGO_BIN_EXE_vkhr"));
    client_env(&mut vkhr);
    let child = vkhr
        .args(["builtin:curly", "--width", "320", "--height", "200", "--validate"])
        // As an installed binary without the source tree: R has no shaders to read.
        .env("VKHR_SHADERS", dir.join("no-shaders-here"))
        .current_dir(&dir)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(log_dir.join("stdout.txt")).unwrap())
        .stderr(std::fs::File::create(log_dir.join("stderr.txt")).unwrap())
        .spawn()
        .expect("start vkhr");
    reaper.0.push(child);
    let log = || format!("stdout:\n{}\nstderr:\n{}\nsway:\n{}", read(&log_dir.join("stdout.txt")), read(&log_dir.join("stderr.txt")), read(&sway_log));
    wait_until("the viewer's window", || read(&log_dir.join("stdout.txt")).contains("vkhr: viewer on"), log);
    let started = read(&log_dir.join("stdout.txt"));
    assert!(started.contains(", Wayland)"), "the viewer did not open on Wayland:\n{}", log());
    // The window is mapped once its first frame is shown; sway then gives it the focus.
    let pid = reaper.0.last().unwrap().id() as u64;
    let focused = || {
        let mut tree = Command::new("swaymsg");
        client_env(&mut tree);
        let out = tree.args(["-t", "get_tree", "-r"]).output().ok()?;
        let tree: serde_json::Value = serde_json::from_slice(&out.stdout).ok()?;
        find_focused(&tree, pid).then_some(())
    };
    wait_until("the viewer's window mapped and focused", || focused().is_some(), log);

    let mut keys = Command::new("wtype");
    client_env(&mut keys);
    let ok = keys.args(["-s", "300", "-k", "r", "-s", "200", "-k", "s", "-s", "200", "-k", "q"]).status().is_ok_and(|s| s.success());
    assert!(ok, "wtype failed\n{}", log());
    let deadline = Instant::now() + Duration::from_secs(60);
    let vkhr = reaper.0.last_mut().unwrap();
    let status = loop {
        if let Some(status) = vkhr.try_wait().unwrap() {
            break status;
        }
        assert!(Instant::now() < deadline, "the viewer did not quit on Q within 60 s\n{}", log());
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(status.success(), "the viewer exited with {status}\n{}", log());
    let err = read(&log_dir.join("stderr.txt"));
    assert!(err.contains("shader reload: no shader folder at") && err.contains("the built-in shaders keep running"), "R did not say what is missing\n{}", log());
    let out = read(&log_dir.join("stdout.txt"));
    let saved = out.lines().find_map(|l| l.strip_prefix("vkhr: saved ")).unwrap_or_else(|| panic!("S saved nothing\n{}", log()));
    let image = image::open(dir.join(saved.trim())).unwrap_or_else(|e| panic!("{saved}: {e}")).to_rgba8();
    let hair = image.pixels().filter(|p| p.0[..3] != BACKGROUND).count();
    let total = (image.width() * image.height()) as usize;
    assert!(hair > total / 50 && hair < total, "the screenshot ({}x{}) has {hair} hair pixels of {total}", image.width(), image.height());
}
