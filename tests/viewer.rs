//! The viewer end to end: a real window under Xvfb, keys sent with xdotool, screenshots
//! checked, a clean exit with no validation errors. Xvfb and xdotool are required
//! (scripts/setup.sh installs them): without them these tests fail, they do not skip.

mod common;

use common::processes::Reaper;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const BACKGROUND: [u8; 3] = [20, 20, 23];

fn require(tool: &str) {
    common::processes::require(tool, "apt-get install xvfb xdotool imagemagick");
}

/// Start Xvfb on a free display number (it picks one and reports it): returns ":N".
fn start_xvfb(reaper: &mut Reaper) -> String {
    require("Xvfb");
    let mut child = Command::new("Xvfb")
        .args(["-displayfd", "1", "-screen", "0", "1024x768x24", "-nolisten", "tcp"])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("start Xvfb");
    let stdout = child.stdout.take().unwrap();
    reaper.0.push(child);
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut line = String::new();
        let _ = BufReader::new(stdout).read_line(&mut line);
        let _ = tx.send(line);
    });
    let line = rx.recv_timeout(Duration::from_secs(20)).expect("Xvfb did not report its display within 20 s");
    let number: u32 = line.trim().parse().unwrap_or_else(|_| panic!("Xvfb reported {line:?} as its display"));
    format!(":{number}")
}

fn xdotool(display: &str, args: &[&str]) -> (bool, String) {
    // Bounded: `--sync` waits forever for what never happens.
    let out = Command::new("timeout")
        .arg("30")
        .arg("xdotool")
        .args(args)
        .env("DISPLAY", display)
        .output()
        .expect("run xdotool");
    (out.status.success(), String::from_utf8_lossy(&out.stdout).into_owned())
}

fn pngs(dir: &Path) -> Vec<PathBuf> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .collect();
    found.sort();
    found
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_default()
}

struct Session {
    display: String,
    dir: PathBuf,
    window: String,
    started: Instant,
}

impl Session {
    fn log(&self) -> String {
        format!("stdout:\n{}\nstderr:\n{}", read(&self.dir.join("stdout.txt")), read(&self.dir.join("stderr.txt")))
    }

    fn key(&self, key: &str) {
        let (ok, _) = xdotool(&self.display, &["key", "--window", &self.window, key]);
        assert!(ok, "xdotool key {key} failed");
    }

    /// Send `key` and wait for a new PNG; returns its pixels.
    fn screenshot(&self, vkhr: &mut Child) -> (PathBuf, image::RgbaImage) {
        let before = pngs(&self.dir).len();
        self.key("s");
        let deadline = Instant::now() + Duration::from_secs(60);
        loop {
            let now = pngs(&self.dir);
            if now.len() > before {
                let path = now.iter().max_by_key(|p| p.metadata().and_then(|m| m.modified()).ok()).unwrap().clone();
                // Written in one go by the program; wait until it decodes.
                let decode_until = Instant::now() + Duration::from_secs(10);
                loop {
                    match image::open(&path) {
                        Ok(img) => return (path, img.to_rgba8()),
                        Err(e) if Instant::now() > decode_until => panic!("{}: {e}", path.display()),
                        Err(_) => std::thread::sleep(Duration::from_millis(100)),
                    }
                }
            }
            if let Some(status) = vkhr.try_wait().unwrap() {
                panic!("vkhr exited ({status}) before saving a screenshot\n{}", self.log());
            }
            assert!(Instant::now() < deadline, "no screenshot within 60 s of pressing S\n{}", self.log());
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

/// Save what the X server shows of the viewer's window (imagemagick's `import`): the frame
/// with the panel over it, as a user sees it.
fn capture(session: &Session, path: &Path) -> image::RgbaImage {
    require("import");
    let ok = Command::new("import")
        .args(["-window", &session.window])
        .arg(path)
        .env("DISPLAY", &session.display)
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    assert!(ok, "import -window failed");
    image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgba8()
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let path = entry.unwrap().path();
        let target = to.join(path.file_name().unwrap());
        if path.is_dir() {
            copy_dir(&path, &target);
        } else {
            std::fs::copy(&path, &target).unwrap();
        }
    }
}

/// Wait (60 s at most) until the viewer's `file` (stdout.txt, stderr.txt) contains `text`.
fn wait_for(session: &Session, vkhr: &mut Child, file: &str, text: &str) {
    let deadline = Instant::now() + Duration::from_secs(60);
    while !read(&session.dir.join(file)).contains(text) {
        if let Some(status) = vkhr.try_wait().unwrap() {
            panic!("vkhr exited ({status}) while waiting for {text:?}\n{}", session.log());
        }
        assert!(Instant::now() < deadline, "no {text:?} in {file} within 60 s\n{}", session.log());
        std::thread::sleep(Duration::from_millis(100));
    }
}

fn hair_pixels(img: &image::RgbaImage) -> usize {
    img.pixels().filter(|p| p.0[..3] != BACKGROUND).count()
}

/// Xvfb, a scratch folder with a copy of the shaders (R reads them there), and the viewer
/// started in it with `args`; returns once its window shows and has the input focus. The
/// viewer is `reaper.0[1]`.
fn launch(reaper: &mut Reaper, tag: &str, args: &[&str]) -> Session {
    let display = start_xvfb(reaper);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    copy_dir(&Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders"), &dir.join("shaders"));

    let vkhr = Command::new(env!("CARGO_BIN_EXE_vkhr"))
        .args(args)
        .arg("--validate")
        .env("DISPLAY", &display)
        // The viewer's key log lines (U: "settings panel shown").
        .env("RUST_LOG", "vkhr::viewer=info")
        // Where R reads the shaders (a copy the test edits).
        .env("VKHR_SHADERS", dir.join("shaders"))
        .env_remove("WAYLAND_DISPLAY")
        .current_dir(&dir)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(dir.join("stdout.txt")).unwrap())
        .stderr(std::fs::File::create(dir.join("stderr.txt")).unwrap())
        .spawn()
        .expect("start vkhr");
    reaper.0.push(vkhr);
    let started = Instant::now();
    let mut session = Session { display: display.clone(), dir: dir.clone(), window: String::new(), started };

    // The window, then the first line the viewer prints once it renders.
    let deadline = started + Duration::from_secs(60);
    loop {
        let (ok, out) = xdotool(&display, &["search", "--name", "vkhr"]);
        if ok && !out.trim().is_empty() && read(&dir.join("stdout.txt")).contains("vkhr: viewer on") {
            session.window = out.lines().next().unwrap().trim().to_string();
            break;
        }
        if let Some(status) = reaper.0[1].try_wait().unwrap() {
            panic!("vkhr exited ({status}) before its window appeared\n{}", session.log());
        }
        assert!(Instant::now() < deadline, "no vkhr window within 60 s\n{}", session.log());
        std::thread::sleep(Duration::from_millis(100));
    }
    // winit takes keys only while its window has the input focus (no window manager gives it).
    let (ok, _) = xdotool(&display, &["windowfocus", "--sync", &session.window]);
    assert!(ok, "xdotool windowfocus failed\n{}", session.log());
    session
}

#[test]
fn viewer_opens_a_window_takes_screenshots_switches_renderer_reloads_shaders_resizes_and_quits_cleanly() {
    require("xdotool");
    let mut reaper = Reaper(Vec::new());
    let session = launch(&mut reaper, "viewer", &["builtin:curly", "--width", "320", "--height", "240"]);
    let (display, dir) = (session.display.clone(), session.dir.clone());
    let (ok, name) = xdotool(&display, &["getwindowname", &session.window]);
    assert!(ok && name.trim() == "vkhr — builtin:curly", "window title {name:?}");

    let (first_path, first) = session.screenshot(&mut reaper.0[1]);
    let name = first_path.file_name().unwrap().to_string_lossy().into_owned();
    assert!(name.starts_with("vkhr-") && name.len() == "vkhr-YYYYMMDD-HHMMSS-mmm.png".len(), "{name}");
    assert_eq!(first.dimensions(), (320, 240));
    let hair = hair_pixels(&first);
    assert!(hair * 100 > 320 * 240, "the screenshot shows hair on only {hair} pixels");
    assert!(read(&dir.join("stdout.txt")).contains(&name), "the saved path is not printed\n{}", session.log());

    // T: the raymarcher, which looks different.
    session.key("t");
    let (_, second) = session.screenshot(&mut reaper.0[1]);
    assert_eq!(second.dimensions(), (320, 240));
    assert!(hair_pixels(&second) * 100 > 320 * 240, "the raymarched screenshot shows no hair");
    let differing = first.pixels().zip(second.pixels()).filter(|(a, b)| a != b).count();
    assert!(differing * 100 > 320 * 240, "raster and raymarch screenshots are (nearly) the same: {differing} pixels differ");

    // Wheel towards the user over the window: zoom out, the hair covers less.
    let (ok, _) = xdotool(&display, &["mousemove", "--window", &session.window, "160", "120", "click", "5", "click", "5", "click", "5"]);
    assert!(ok, "xdotool click failed");
    let (_, third) = session.screenshot(&mut reaper.0[1]);
    let (before, after) = (hair_pixels(&second), hair_pixels(&third));
    assert!(after * 10 < before * 9 && after > 0, "zooming out left {after} hair pixels of {before}");

    // Left-drag: the camera orbits, the picture changes.
    let w = session.window.as_str();
    let drag = ["mousemove", "--window", w, "100", "120", "mousedown", "1", "mousemove", "--window", w, "160", "130",
        "mousemove", "--window", w, "220", "140", "mouseup", "1"];
    let (ok, _) = xdotool(&display, &drag);
    assert!(ok, "xdotool drag failed");
    let (_, fourth) = session.screenshot(&mut reaper.0[1]);
    let differing = third.pixels().zip(fourth.pixels()).filter(|(a, b)| a != b).count();
    assert!(differing * 100 > 320 * 240, "orbiting changed only {differing} pixels");

    // U: the settings panel over the window. Screenshots come from the renderer's output, so
    // the next one is the same picture (nothing else changed), without the panel.
    session.key("u");
    std::thread::sleep(Duration::from_millis(500));
    let (_, fifth) = session.screenshot(&mut reaper.0[1]);
    let differing = fourth.pixels().zip(fifth.pixels()).filter(|(a, b)| a != b).count();
    assert!(differing * 100 < 320 * 240, "the screenshot with the panel shown differs on {differing} pixels");
    assert!(read(&dir.join("stderr.txt")).contains("settings panel shown"), "U did not show the panel\n{}", session.log());

    // R with a GLSL error: the message on stderr, the old pipelines keep running.
    let composite = dir.join("shaders/composite/composite.comp");
    let source = std::fs::read_to_string(&composite).unwrap();
    std::fs::write(&composite, format!("{source}\nsyntax error\n")).unwrap();
    session.key("r");
    wait_for(&session, &mut reaper.0[1], "stderr.txt", "composite.comp:");
    let (_, sixth) = session.screenshot(&mut reaper.0[1]);
    assert_eq!(fifth.as_raw(), sixth.as_raw(), "a failed reload changed the picture");
    // R with a visible change: every pixel the composite writes green. Without meshes it
    // writes the hair's screen rect (the rest is cleared to the background): the hair turns
    // green, every other pixel is green or the background.
    let background = fifth.get_pixel(0, 0).0;
    let green_or_background = |image: &image::RgbaImage| image.pixels().all(|p| p.0 == [0, 255, 0, 255] || p.0 == background);
    let hair = fifth.pixels().filter(|p| p.0 != background).count();
    assert!(hair * 100 > 320 * 240, "too little hair shows: {hair} pixels");
    let green = source.replace(
        "imageStore(output_image, p, vec4(linear_to_srgb(color), 1.0));",
        "imageStore(output_image, p, vec4(0.0, 1.0, 0.0, 1.0));",
    );
    assert_ne!(green, source, "composite.comp changed: update this test");
    std::fs::write(&composite, green).unwrap();
    session.key("r");
    wait_for(&session, &mut reaper.0[1], "stdout.txt", "reloaded");
    let (_, seventh) = session.screenshot(&mut reaper.0[1]);
    let hair_green = fifth.pixels().zip(seventh.pixels()).all(|(before, after)| before.0 == background || after.0 == [0, 255, 0, 255]);
    assert!(hair_green && green_or_background(&seventh), "the reloaded shader is not in use\n{}", session.log());

    // A new window size: a renderer of that size (with the reloaded shaders) draws the frame.
    let (ok, _) = xdotool(&display, &["windowsize", &session.window, "400", "200"]);
    assert!(ok, "xdotool windowsize failed");
    wait_for(&session, &mut reaper.0[1], "stderr.txt", "renderer resized to 400x200");
    let (_, eighth) = session.screenshot(&mut reaper.0[1]);
    assert_eq!(eighth.dimensions(), (400, 200), "{}", session.log());
    let green = eighth.pixels().filter(|p| p.0 == [0, 255, 0, 255]).count();
    assert!(green_or_background(&eighth) && green * 100 > 400 * 200, "the resized renderer lost the reloaded shader ({green} green)\n{}", session.log());

    // S then Q at once: the screenshot is still taken before the exit.
    let shots = pngs(&dir).len();
    let (ok, _) = xdotool(&display, &["key", "--window", &session.window, "s", "q"]);
    assert!(ok, "xdotool key s q failed");
    let quit = Instant::now();
    let status = loop {
        if let Some(status) = reaper.0[1].try_wait().unwrap() {
            break status;
        }
        assert!(quit.elapsed() < Duration::from_secs(60), "vkhr did not exit within 60 s of Q\n{}", session.log());
        std::thread::sleep(Duration::from_millis(50));
    };
    let stderr = read(&dir.join("stderr.txt"));
    assert_eq!(status.code(), Some(0), "{}", session.log());
    assert_eq!(pngs(&dir).len(), shots + 1, "the screenshot pressed just before Q is missing\n{}", session.log());
    assert!(!stderr.contains("panicked"), "{stderr}");
    let bad: Vec<&str> =
        stderr.lines().filter(|l| l.contains("validation") && l.to_ascii_lowercase().contains("error")).collect();
    assert!(bad.is_empty(), "validation errors:\n{}", bad.join("\n"));
    eprintln!("viewer test took {:.1} s", session.started.elapsed().as_secs_f64());
    let _ = std::fs::remove_dir_all(&dir);
}

/// The README's picture of the viewer: the real window with the panel open, taken here and
/// checked (the settings over the left of the frame, the frame's figures at the top right,
/// the rest is the frame). Written to
/// `target/docs/viewer.png`; with `VKHR_UPDATE_DOCS=1` also to `docs/viewer.png`.
#[test]
fn readme_screenshot_of_the_viewer_with_the_panel() {
    require("xdotool");
    let mut reaper = Reaper(Vec::new());
    let session = launch(&mut reaper, "readme", &["builtin:curly", "--width", "900", "--height", "640"]);
    session.key("u");
    wait_for(&session, &mut reaper.0[1], "stderr.txt", "settings panel shown");
    // The frame without the panel (S never includes it), then the window as shown. Two frames
    // first (each S waits for its own): egui lays a new window out unseen in its first frame.
    session.screenshot(&mut reaper.0[1]);
    let (_, frame) = session.screenshot(&mut reaper.0[1]);
    assert_eq!(frame.dimensions(), (900, 640));
    std::thread::sleep(Duration::from_secs(1));
    let out = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/docs");
    std::fs::create_dir_all(&out).unwrap();
    let path = out.join("viewer.png");
    let shown = capture(&session, &path);
    assert_eq!(shown.dimensions(), (900, 640));
    let differ = |xs: std::ops::Range<u32>, ys: std::ops::Range<u32>| {
        let mut n = 0;
        for y in ys {
            for x in xs.clone() {
                let (a, b) = (shown.get_pixel(x, y).0, frame.get_pixel(x, y).0);
                n += (0..3).any(|i| (a[i] as i32 - b[i] as i32).abs() > 2) as u32;
            }
        }
        n
    };
    // The settings over the frame's left, the frame's figures at the top right, the frame
    // itself between them and below the figures.
    let (panel, figures) = (differ(20..260, 0..640), differ(620..880, 20..200));
    let rest = differ(330..580, 0..640) + differ(620..900, 420..640);
    assert!(panel > 240 * 640 / 2, "the panel is not over the frame's left ({panel} pixels differ)");
    assert!(figures > 260 * 180 / 2, "the frame's figures are not at the top right ({figures} pixels differ)");
    assert!(rest < (250 * 640 + 280 * 220) / 50, "the window shows another frame than the renderer's ({rest} pixels differ)");
    assert!(hair_pixels(&frame) * 20 > 900 * 640, "no hair in the frame");
    if std::env::var_os("VKHR_UPDATE_DOCS").is_some_and(|v| v == "1") {
        std::fs::copy(&path, Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/viewer.png")).unwrap();
        eprintln!("updated docs/viewer.png");
    }
    // The panel's "Scene" section, then its "Save scene": the file loads to the frame shown.
    let w = &session.window;
    let (ok, _) = xdotool(&session.display, &["mousemove", "--window", w, "50", "163", "click", "1"]);
    assert!(ok, "xdotool click failed");
    // Two more frames (each S waits for its own), so that the section is laid out open.
    session.screenshot(&mut reaper.0[1]);
    session.screenshot(&mut reaper.0[1]);
    let (ok, _) = xdotool(&session.display, &["mousemove", "--window", w, "60", "186", "click", "1"]);
    assert!(ok, "xdotool click failed");
    wait_for(&session, &mut reaper.0[1], "stdout.txt", "vkhr: saved vkhr-scene-");
    let stdout = read(&session.dir.join("stdout.txt"));
    let saved = stdout.lines().find_map(|l| l.strip_prefix("vkhr: saved ").filter(|p| p.ends_with(".ron"))).unwrap().trim().to_string();
    let reloaded = session.dir.join("reloaded.png");
    let out = Command::new(env!("CARGO_BIN_EXE_vkhr"))
        .args([saved.as_str(), "--headless", "--width", "900", "--height", "640", "--validate", "--screenshot"])
        .arg(&reloaded)
        .current_dir(&session.dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{saved} did not render: {}", String::from_utf8_lossy(&out.stderr));
    let reloaded = image::open(&reloaded).unwrap().to_rgba8();
    let diff: f64 = reloaded.as_raw().iter().zip(frame.as_raw()).map(|(a, b)| (*a as f64 - *b as f64).abs()).sum::<f64>() / frame.as_raw().len() as f64;
    assert!(diff < 0.05, "the saved scene renders {diff:.3} of 255 away from the viewer's frame");

    session.key("q");
    let deadline = Instant::now() + Duration::from_secs(60);
    let status = loop {
        if let Some(status) = reaper.0[1].try_wait().unwrap() {
            break status;
        }
        assert!(Instant::now() < deadline, "Q did not quit within 60 s\n{}", session.log());
        std::thread::sleep(Duration::from_millis(100));
    };
    assert!(status.success(), "vkhr exited with {status}\n{}", session.log());
}

#[test]
fn without_a_display_vkhr_says_so_and_renders_headless() {
    let out = Command::new(env!("CARGO_BIN_EXE_vkhr"))
        .args(["builtin:curly", "--width", "64", "--height", "48", "--validate"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("WAYLAND_SOCKET")
        .output()
        .expect("run vkhr");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let line = stderr.lines().find(|l| l.starts_with("vkhr: no display (")).unwrap_or_else(|| panic!("{stderr}"));
    assert!(line.ends_with("); rendering headless") && !line.contains(".rs:"), "{line}");
    assert!(String::from_utf8_lossy(&out.stdout).contains("64x48"), "no headless report");
}

/// A 12 x 12 patch of straight strands written as `patch.hair` in `dir`.
fn write_patch(dir: &Path) -> PathBuf {
    let mut points = Vec::new();
    for i in 0..12 {
        for j in 0..12 {
            points.extend((0..=6).map(|k| glam::Vec3::new(i as f32 * 0.4, 3.0 - k as f32, j as f32 * 0.4)));
        }
    }
    let style = vkhr::hair::HairStyle {
        name: "patch".into(),
        strand_segments: vec![6; 144],
        points,
        thickness: None,
        transparency: None,
        colors: None,
        default_thickness: vkhr::hair::DEFAULT_THICKNESS,
        default_transparency: 0.0,
        default_color: vkhr::hair::DEFAULT_COLOR,
        info: String::new(),
        shading: Default::default(),
    };
    let hair = dir.join("patch.hair");
    vkhr::hair::yuksel::write_file(&style, &hair).unwrap();
    hair
}

/// The reference renderer in the viewer: samples accumulate frame after frame up to
/// `reference_samples`, shown through the GPU's output image (validation on).
#[test]
fn the_viewer_accumulates_the_reference_renderer() {
    let mut reaper = Reaper(Vec::new());
    let display = start_xvfb(&mut reaper);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("viewer-reference-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let hair = write_patch(&dir);
    let out = Command::new("timeout")
        .arg("120")
        .arg(env!("CARGO_BIN_EXE_vkhr"))
        .arg(&hair)
        .args(["--width", "96", "--height", "72", "--frames", "6", "--validate", "--renderer", "reference", "--set", "reference_samples=4"])
        .env("DISPLAY", &display)
        .env_remove("WAYLAND_DISPLAY")
        .env("RUST_LOG", "info")
        .current_dir(&dir)
        .stdin(Stdio::null())
        .output()
        .expect("run vkhr");
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(0), "stdout:\n{stdout}\nstderr:\n{stderr}");
    assert!(stdout.contains("presented 6 frames"), "{stdout}");
    assert!(!stderr.contains("panicked") && !stderr.contains("VUID"), "{stderr}");
    // One sample per pixel a frame, then no more once converged.
    for k in 1..=4 {
        assert!(stderr.contains(&format!("reference: {k} samples per pixel")), "no frame reached {k} samples:\n{stderr}");
    }
    assert!(!stderr.contains("reference: 5 samples per pixel"), "{stderr}");
}

/// The viewer's memory stays flat: 300 frames of a small style under Xvfb (`--frames` ends
/// it), resident memory at frame 100 and at the end from the viewer's own summary line.
#[test]
fn viewer_memory_stays_flat_over_three_hundred_frames() {
    let mut reaper = Reaper(Vec::new());
    let display = start_xvfb(&mut reaper);
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("viewer-soak-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // A small patch, so that 300 frames take seconds on a CPU driver.
    let hair = write_patch(&dir);
    let mut vkhr = Command::new(env!("CARGO_BIN_EXE_vkhr"))
        .arg(&hair)
        .args(["--width", "160", "--height", "120", "--frames", "300", "--validate", "--set", "animate=on", "--renderer", "hybrid"])
        .args(["--set", "lod_near=0.5", "--set", "lod_far=100"])
        .env("DISPLAY", &display)
        .env_remove("WAYLAND_DISPLAY")
        .current_dir(&dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start vkhr");
    let deadline = Instant::now() + Duration::from_secs(300);
    while vkhr.try_wait().unwrap().is_none() {
        assert!(Instant::now() < deadline, "the viewer did not finish 300 frames within 300 s");
        std::thread::sleep(Duration::from_millis(100));
    }
    let out = vkhr.wait_with_output().unwrap();
    let (stdout, stderr) = (String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    assert_eq!(out.status.code(), Some(0), "stdout:\n{stdout}\nstderr:\n{stderr}");
    let summary = stdout.lines().find(|l| l.starts_with("vkhr: viewer presented")).unwrap_or_else(|| panic!("no summary line:\n{stdout}"));
    eprintln!("{summary}");
    assert!(summary.contains("presented 300 frames"), "{summary}");
    let mib = |after: &str| -> f64 {
        let rest = summary.split(after).nth(1).unwrap_or_else(|| panic!("{summary}"));
        rest.trim_start().split(' ').next().unwrap().parse().unwrap_or_else(|_| panic!("{summary}"))
    };
    let (at_100, at_end) = (mib("resident memory"), mib("MiB at frame 100,"));
    assert!(at_end - at_100 < 8.0, "the viewer's resident memory grew {:.1} MiB from frame 100 to 300: {summary}", at_end - at_100);
    assert!(!stderr.contains("panicked"), "{stderr}");
}
