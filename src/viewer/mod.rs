//! The interactive viewer: a winit window, a swapchain, the same `Renderer` as headless.
//!
//! Mouse: left-drag orbits, middle-drag pans, the wheel zooms. Keys: Q/Esc quit, S saves a
//! screenshot, T swaps the current and previous renderer, L toggles light rotation, F11
//! toggles fullscreen, U toggles the settings panel (egui), R recompiles the shaders (from
//! `VKHR_SHADERS`, else `./shaders`, else the source tree's) and rebuilds the renderer: a GLSL
//! error shows in the panel and the old pipelines keep running. A file dropped on the window
//! loads like a command-line INPUT (a load error shows in the panel; the old hair stays).
//! While the panel has the keyboard focus (typing a value) or the pointer, the shortcuts and
//! the orbit do not react. Screenshots come from the renderer's output: never with the panel.

pub mod actions;
pub mod hierarchy;
pub mod layout;
pub mod orbit;
pub mod panel;
mod reference;
pub mod scene_view;

use crate::cli::Cli;
use crate::gpu::swapchain::{self, Presented};
use crate::gpu::{ContextOptions, GpuContext, Swapchain, ValidationCounts};
use crate::render::camera::Camera;
use crate::render::{Renderer, SceneContent, Submission};
use crate::settings::{RenderSettings, RendererKind, SettingValue};
use anyhow::{Context as _, Result};
use orbit::Orbit;
use panel::PanelStats;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use std::path::PathBuf;
use std::sync::Arc;
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, KeyCode, NamedKey, PhysicalKey};
use winit::window::{Fullscreen, Window, WindowId};

/// Degrees the light turns about +Y per frame while L is on.
pub const LIGHT_DEGREES_PER_FRAME: f32 = 0.5;

/// The event loop, or why there is none (no display): the caller then renders headless.
pub fn event_loop() -> std::result::Result<EventLoop<()>, String> {
    EventLoop::new().map_err(|e| display_reason(&e.to_string()))
}

/// winit's error text without the source location it starts with ("os error at FILE:LINE: ").
fn display_reason(text: &str) -> String {
    match text.strip_prefix("os error at ").and_then(|rest| rest.split_once(": ")) {
        Some((_, reason)) => reason.to_string(),
        None => text.to_string(),
    }
}

/// Run the viewer until the user quits. Errors (and validation errors) come back as `Err`.
pub fn run(
    event_loop: EventLoop<()>,
    cli: &Cli,
    settings: RenderSettings,
    content: SceneContent,
    scene: crate::scene_edit::EditableScene,
) -> Result<()> {
    event_loop.set_control_flow(ControlFlow::Poll);
    let previous = if settings.renderer == RendererKind::Raymarch { RendererKind::Raster } else { RendererKind::Raymarch };
    let mut app = Viewer {
        cli: cli.clone(),
        settings,
        previous,
        content,
        last_good: scene.file.clone(),
        scene,
        scenes: panel::scene_choices(&cli.input),
        live: None,
        validation: None,
        error: None,
    };
    event_loop.run_app(&mut app).context("the window's event loop failed")?;
    // Everything on the GPU goes before the check, so that teardown is validated too.
    app.live = None;
    if let Some(e) = app.error.take() {
        return Err(e);
    }
    if let Some(validation) = &app.validation {
        let errors = validation.errors();
        if errors > 0 {
            anyhow::bail!("the validation layer reported {errors} errors (first: {:?})", validation.messages().first());
        }
    }
    Ok(())
}

struct Viewer {
    cli: Cli,
    settings: RenderSettings,
    /// What T switches to.
    previous: RendererKind,
    /// The hair styles and meshes on show.
    content: SceneContent,
    /// What the scene panel edits, and the last description that placed without error.
    scene: crate::scene_edit::EditableScene,
    last_good: crate::scene::SceneFile,
    /// What the panel's scene picker offers.
    scenes: Vec<String>,
    live: Option<Live>,
    validation: Option<Arc<ValidationCounts>>,
    error: Option<anyhow::Error>,
}

/// What exists while the window does. Fields drop in order: the renderer and the swapchain
/// (surface) before the window, the context last.
struct Live {
    /// Before the renderer and the context: its Vulkan objects go first.
    gui: Gui,
    /// The reference renderer's progressive state (while `renderer` is `reference`).
    reference: Option<reference::ReferenceView>,
    renderer: Renderer,
    swapchain: Swapchain,
    window: Arc<Window>,
    ctx: Arc<GpuContext>,
    orbit: Orbit,
    rotate_light: bool,
    screenshot: bool,
    resized: bool,
    cursor: Option<(f64, f64)>,
    left: bool,
    middle: bool,
    frames: u64,
    /// Wall time between presented frames (ms), and when the last one was shown.
    frame_times: Vec<f32>,
    last_present: Option<std::time::Instant>,
    /// Resident host memory (KiB) when the 100th frame was shown.
    resident_at_100: Option<u64>,
    /// The settings panel is shown (U).
    panel: bool,
    /// Submit each pass on its own (the panel's checkbox): exact per-pass times on lavapipe.
    profile_passes: bool,
    stats: PanelStats,
    /// `animate` and `animation_amplitude` the renderer was made with (they need a new one).
    built_animation: (bool, f32),
    /// A window size no renderer could be built for: the old one stays, its image scaled to
    /// the window, and that size is not tried again until the window changes.
    refused_size: Option<(u32, u32)>,
    /// A scene picked in the panel, loaded when the next frame starts.
    pending_scene: Option<String>,
    /// VSync, Fullscreen and Help as the panel shows them.
    toggles: actions::WindowToggles,
    /// Buttons pressed in the panel, carried out when the next frame starts.
    pending_actions: Vec<actions::PanelAction>,
    /// A transform or material edited in the scene panel, applied once the drag ends.
    scene_dirty: bool,
}

/// The settings panel's egui state and its Vulkan painter.
struct Gui {
    painter: egui_ash_renderer::Renderer<egui_ash_renderer::allocator::DefaultAllocator>,
    ctx: egui::Context,
    state: egui_winit::State,
}

impl Gui {
    fn new(ctx: &GpuContext, window: &Window, format: ash::vk::Format) -> Result<Gui> {
        let painter = egui_ash_renderer::Renderer::with_default_allocator(
            &ctx.instance,
            ctx.physical_device,
            ctx.device.clone(),
            egui_ash_renderer::RenderMode::DynamicRendering(egui_ash_renderer::DynamicRendering {
                color_attachment_format: format,
                depth_attachment_format: None,
                stencil_attachment_format: None,
            }),
            // One frame in flight (present waits); a UNORM swapchain: the shader encodes sRGB.
            egui_ash_renderer::Options { in_flight_frames: 1, srgb_framebuffer: false, ..Default::default() },
        )
        .context("cannot create the panel's renderer")?;
        let egui_ctx = egui::Context::default();
        let max_side = ctx.properties.limits.max_image_dimension2_d as usize;
        let state = egui_winit::State::new(
            egui_ctx.clone(),
            egui::ViewportId::ROOT,
            window,
            Some(window.scale_factor() as f32),
            None,
            Some(max_side),
        );
        Ok(Gui { painter, ctx: egui_ctx, state })
    }

    fn wants_keyboard(&self) -> bool {
        self.ctx.egui_wants_keyboard_input()
    }

    fn wants_pointer(&self) -> bool {
        self.ctx.egui_wants_pointer_input() || self.ctx.is_pointer_over_egui()
    }
}

/// An error for the user on stderr, one line per error.
fn print_message(text: &str) {
    for line in text.lines() {
        eprintln!("vkhr: {line}");
    }
}

impl Live {
    /// An error for the user: on stderr and in red in the panel (shown).
    fn show_message(&mut self, text: String) {
        print_message(&text);
        self.stats.message = Some(text);
        self.panel = true;
    }
}

fn build(ctx: &Arc<GpuContext>, content: &SceneContent, settings: &RenderSettings, camera: &Camera, width: u32, height: u32) -> Result<Renderer> {
    Renderer::for_scene(ctx.clone(), &content.refs(), &content.meshes, settings, camera, width, height)
}

fn window_size(window: &Window) -> (u32, u32) {
    let s = window.inner_size();
    (s.width, s.height)
}

impl Viewer {
    fn start(&mut self, event_loop: &ActiveEventLoop) -> Result<Live> {
        let attributes = Window::default_attributes()
            .with_title(format!("vkhr — {}", self.cli.input))
            .with_inner_size(PhysicalSize::new(self.cli.width, self.cli.height))
            .with_resizable(true);
        let window = Arc::new(event_loop.create_window(attributes).context("cannot open a window")?);
        let display = window.display_handle().context("no display handle")?.as_raw();
        let handle = window.window_handle().context("no window handle")?.as_raw();
        let options = ContextOptions {
            gpu: self.cli.gpu.clone(),
            validate: self.cli.validate,
            instance_extensions: swapchain::required_instance_extensions(display)?,
            device_extensions: swapchain::required_device_extensions(),
        }
        .with_env();
        let ctx = Arc::new(GpuContext::new(&options)?);
        self.validation = Some(ctx.validation.clone());
        let (mut width, mut height) = window_size(&window);
        if width == 0 || height == 0 {
            (width, height) = (self.cli.width, self.cli.height);
        }
        let swapchain = Swapchain::new(ctx.clone(), display, handle, (width, height), !self.cli.no_vsync)?;
        if swapchain.extent.width > 0 && swapchain.extent.height > 0 {
            (width, height) = (swapchain.extent.width, swapchain.extent.height);
        }
        let orbit = scene_view::orbit_for(&self.content, &self.settings, self.cli.camera_distance, width as f32 / height as f32);
        let camera = orbit.camera(&self.settings, width as f32 / height as f32);
        let renderer = build(&ctx, &self.content, &self.settings, &camera, width, height)?;
        let gui = Gui::new(&ctx, &window, swapchain.format)?;
        let backend = match display {
            raw_window_handle::RawDisplayHandle::Wayland(_) => "Wayland",
            raw_window_handle::RawDisplayHandle::Xlib(_) | raw_window_handle::RawDisplayHandle::Xcb(_) => "X11",
            _ => "native",
        };
        println!("vkhr: viewer on {} ({}x{}, {:?}, {backend})", ctx.device_name, width, height, swapchain.present_mode);
        Ok(Live {
            reference: None,
            gui,
            renderer,
            swapchain,
            window,
            ctx,
            orbit,
            rotate_light: false,
            screenshot: false,
            resized: false,
            cursor: None,
            left: false,
            middle: false,
            frames: 0,
            frame_times: Vec::new(),
            last_present: None,
            resident_at_100: None,
            panel: false,
            profile_passes: false,
            stats: PanelStats::default(),
            built_animation: (self.settings.animate, self.settings.animation_amplitude),
            refused_size: None,
            pending_scene: None,
            toggles: actions::WindowToggles { vsync: !self.cli.no_vsync, fullscreen: false, help: false },
            pending_actions: Vec::new(),
            scene_dirty: false,
        })
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, error: anyhow::Error) {
        if self.error.is_none() {
            self.error = Some(error);
        }
        event_loop.exit();
    }

    fn key(&mut self, event_loop: &ActiveEventLoop, key: KeyCode) {
        let Some(live) = self.live.as_mut() else { return };
        match key {
            KeyCode::KeyQ | KeyCode::Escape => {
                // An S pressed just before (in the same batch of events) still gets its frame.
                if live.screenshot {
                    if let Err(e) = self.frame() {
                        return self.fail(event_loop, e);
                    }
                }
                event_loop.exit();
            }
            KeyCode::KeyS => live.screenshot = true,
            KeyCode::KeyT => self.toggle_renderer(),
            KeyCode::KeyL => {
                live.rotate_light = !live.rotate_light;
                log::info!("light rotation {}", if live.rotate_light { "on" } else { "off" });
            }
            KeyCode::F11 => {
                live.toggles.fullscreen = live.window.fullscreen().is_none();
                live.set_fullscreen();
            }
            KeyCode::KeyU => {
                live.panel = !live.panel;
                if !live.panel {
                    // Nothing stays focused (or keeps the keys) while the panel is hidden.
                    live.gui.ctx.memory_mut(|m| m.stop_text_input());
                }
                log::info!("settings panel {}", if live.panel { "shown" } else { "hidden" });
            }
            KeyCode::KeyR => self.reload_shaders(),
            _ => {}
        }
    }

    /// T or the panel's button: swap the current and the previous renderer.
    fn toggle_renderer(&mut self) {
        let (now, next) = (self.settings.renderer, self.previous);
        match self.settings.edit(|d| d.renderer = next) {
            Ok(()) => self.previous = now,
            Err(e) => log::warn!("renderer: {e}"),
        }
        log::info!("renderer: {}", self.settings.renderer.show_setting());
    }

    /// What the panel's buttons asked for in the last frame, as their keys would do it.
    fn panel_actions(&mut self) -> Result<()> {
        let Some(live) = self.live.as_mut() else { return Ok(()) };
        for action in std::mem::take(&mut live.pending_actions) {
            match action {
                actions::PanelAction::Screenshot => {
                    if let Some(live) = self.live.as_mut() {
                        live.screenshot = true;
                    }
                }
                actions::PanelAction::ToggleRenderer => self.toggle_renderer(),
                actions::PanelAction::RecompileShaders => self.reload_shaders(),
                actions::PanelAction::ProfilerSnapshot => {
                    let Some(live) = self.live.as_ref() else { continue };
                    let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
                    let path = PathBuf::from(actions::profiler_csv_name(now.as_millis() as u64));
                    std::fs::write(&path, actions::profiler_csv(&live.stats.history)).with_context(|| format!("{}: cannot write", path.display()))?;
                    println!("vkhr: saved {}", path.display());
                }
                actions::PanelAction::VsyncChanged => {
                    let Some(live) = self.live.as_mut() else { continue };
                    let size = window_size(&live.window);
                    live.swapchain.set_vsync(live.toggles.vsync, size)?;
                    log::info!("vsync {}: {:?}", if live.toggles.vsync { "on" } else { "off" }, live.swapchain.present_mode);
                }
                actions::PanelAction::SaveScene => {
                    let Some(live) = self.live.as_ref() else { continue };
                    let camera = scene_view::camera_desc(&live.orbit, &self.content, &self.settings);
                    let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
                    let path = PathBuf::from(crate::scene_edit::saved_scene_name(now.as_millis() as u64));
                    // A folder that cannot be written is the user's to fix: say so, keep running.
                    match std::fs::write(&path, self.scene.to_ron(&self.settings, camera)) {
                        Ok(()) => println!("vkhr: saved {}", path.display()),
                        Err(e) => self.show_message(format!("Save scene: {}: cannot write: {e}", path.display())),
                    }
                }
                actions::PanelAction::FullscreenChanged => {
                    if let Some(live) = self.live.as_mut() {
                        live.set_fullscreen();
                    }
                }
            }
        }
        Ok(())
    }

    /// An error for the user: on stderr (one line per error) and in red in the panel (shown).
    fn show_message(&mut self, text: String) {
        match self.live.as_mut() {
            Some(live) => live.show_message(text),
            None => print_message(&text),
        }
    }

    /// R: recompile every shader; on success a new renderer (all pipelines from the new
    /// modules), on error the running one stays.
    fn reload_shaders(&mut self) {
        let dir = shader_dir();
        if !dir.is_dir() {
            return self.show_message(format!(
                "shader reload: no shader folder at {} (set VKHR_SHADERS to a copy of vkhr's shaders/); the built-in shaders keep running",
                dir.display()
            ));
        }
        let before = crate::gpu::shaders::snapshot_overrides();
        let count = match crate::gpu::shaders::reload_from(&dir) {
            Ok(count) => count,
            Err(text) => return self.show_message(text),
        };
        let Some(live) = self.live.as_mut() else { return };
        let aspect = live.renderer.width as f32 / live.renderer.height as f32;
        let camera = live.orbit.camera(&self.settings, aspect);
        let (width, height) = (live.renderer.width, live.renderer.height);
        // Built beside the old one, so that a failure leaves the old pipelines running.
        match build(&live.ctx, &self.content, &self.settings, &camera, width, height) {
            Ok(renderer) => {
                live.renderer = renderer;
                live.built_animation = (self.settings.animate, self.settings.animation_amplitude);
                live.stats.message = None;
                // New pipelines or content may fit the window a refusal kept out: try it again.
                live.refused_size = None;
                println!("vkhr: reloaded {count} shader stages from {}", dir.display());
            }
            Err(e) => {
                // The running renderer was built from the previous table: keep them together,
                // so that a later rebuild (a resize) does not pick up the failed modules.
                crate::gpu::shaders::restore_overrides(before);
                self.show_message(format!("shader reload: {e:#}"));
            }
        }
    }

    /// A file dropped on the window or a scene picked in the panel: load it like a
    /// command-line INPUT and render it instead. A scene brings its settings (then the command
    /// line's `--renderer`/`--set`) and camera.
    fn load(&mut self, input: String) {
        let (scene, loaded) = match crate::scene_edit::EditableScene::load(&input).and_then(|scene| Ok((scene.loaded()?, scene))) {
            Ok((loaded, scene)) => (scene, loaded),
            Err(e) => return self.show_message(e.to_string()),
        };
        let (mut settings, mut distance) = (self.settings.clone(), self.cli.camera_distance);
        if let Some(extras) = &loaded.scene {
            settings = match crate::input::settings_over(extras.settings.clone(), &self.cli) {
                Ok(s) => s,
                Err(e) => return self.show_message(format!("{input}: {e:#}")),
            };
            distance = self.cli.camera_distance.or(extras.camera_distance);
        }
        crate::input::report_to_stderr(&input, &loaded.report);
        let content = loaded.prepare();
        let Some(live) = self.live.as_mut() else { return };
        let (width, height) = (live.renderer.width, live.renderer.height);
        let aspect = width as f32 / height as f32;
        let orbit = scene_view::orbit_for(&content, &settings, distance, aspect);
        let camera = orbit.camera(&settings, aspect);
        match build(&live.ctx, &content, &settings, &camera, width, height) {
            Ok(renderer) => {
                live.renderer = renderer;
                live.orbit = orbit;
                live.refused_size = None;
                live.built_animation = (settings.animate, settings.animation_amplitude);
                live.stats.message = None;
                live.scene_dirty = false;
                live.window.set_title(&format!("vkhr — {input}"));
                println!(
                    "vkhr: loaded {input} ({} styles, {} strands, {} segments, {} meshes)",
                    content.styles.len(),
                    content.strands(),
                    content.segments(),
                    content.meshes.len()
                );
                if settings.renderer == self.previous {
                    self.previous = self.settings.renderer;
                }
                self.content = content;
                self.last_good = scene.file.clone();
                self.scene = scene;
                self.settings = settings;
                self.cli.input = input;
                self.cli.camera_distance = distance;
            }
            Err(e) => self.show_message(format!("{input}: {e:#}")),
        }
    }

    fn frame(&mut self) -> Result<()> {
        if let Some(scene) = self.live.as_mut().and_then(|l| l.pending_scene.take()) {
            log::info!("panel: scene {scene}");
            self.load(scene);
        }
        self.panel_actions()?;
        let Some(live) = self.live.as_mut() else { return Ok(()) };
        let size = window_size(&live.window);
        if live.resized {
            live.resized = false;
            live.swapchain.recreate(size)?;
        }
        let extent = live.swapchain.extent;
        if extent.width == 0 || extent.height == 0 {
            // Minimised: nothing to draw until the window has an area again.
            if size.0 > 0 && size.1 > 0 {
                live.swapchain.recreate(size)?;
            }
            return Ok(());
        }
        let aspect = extent.width as f32 / extent.height as f32;
        // The panel first: its edits apply to this frame (a new placement of the content too).
        let mut ui_output = None;
        if live.panel {
            let input = live.gui.state.take_egui_input(&live.window);
            let mut camera_view = scene_view::camera_view(&live.orbit, &self.content, &self.settings);
            let before = camera_view;
            let facts = scene_view::facts(&self.content);
            let extent = live.orbit.radius;
            let mut out = layout::PanelOutputs::default();
            let output = live.gui.ctx.run_ui(input, |ui| {
                out = layout::windows(
                    ui.ctx(),
                    layout::PanelInputs {
                        settings: &mut self.settings,
                        stats: &live.stats,
                        profile: &mut live.profile_passes,
                        current: &self.cli.input,
                        scenes: &self.scenes,
                        toggles: &mut live.toggles,
                        scene: &mut self.scene.file,
                        camera: &mut camera_view,
                        facts: &facts,
                        extent,
                    },
                );
            });
            live.pending_actions.extend(out.pressed);
            live.gui.state.handle_platform_output(&live.window, output.platform_output.clone());
            let changed = out.changed;
            if changed.iter().any(|n| *n == "camera_yaw" || *n == "camera_pitch") {
                live.orbit.yaw = self.settings.camera_yaw;
                live.orbit.pitch = self.settings.camera_pitch;
            }
            if !changed.is_empty() {
                log::info!("panel: changed {}", changed.join(", "));
            }
            let edits = out.scene;
            scene_view::apply_camera(&mut live.orbit, &mut self.settings, &self.content, &before, &camera_view, &edits);
            if edits.light {
                scene_view::apply_light(&self.scene, &self.content, &mut self.settings);
            }
            live.scene_dirty |= edits.content;
            if edits.save {
                live.pending_actions.push(actions::PanelAction::SaveScene);
            }
            ui_output = Some(output);
            if out.picked.is_some() {
                // Loaded at the start of the next frame: this one's panel output refers to
                // the renderer it was laid out with.
                live.pending_scene = out.picked;
            }
        }
        if live.scene_dirty && !live.gui.ctx.egui_is_using_pointer() {
            // Once the drag ends: the content placed again, the camera kept where it was.
            live.scene_dirty = false;
            self.replace_content()?;
        }
        let Some(live) = self.live.as_mut() else { return Ok(()) };
        let animation = (self.settings.animate, self.settings.animation_amplitude);
        if animation != live.built_animation {
            // Animation sizes the volume and needs its own pass: a new renderer, built beside
            // the old one, which stays (with the animation it was built for) if it fails.
            let camera = live.orbit.camera(&self.settings, aspect);
            let (width, height) = (live.renderer.width, live.renderer.height);
            match build(&live.ctx, &self.content, &self.settings, &camera, width, height) {
                Ok(renderer) => {
                    drop(std::mem::replace(&mut live.renderer, renderer));
                    live.built_animation = animation;
                    live.refused_size = None;
                    log::info!("renderer rebuilt (animate {})", animation.0);
                }
                Err(e) => {
                    let (animate, amplitude) = live.built_animation;
                    if let Err(undo) = self.settings.edit(|d| (d.animate, d.animation_amplitude) = (animate, amplitude)) {
                        log::warn!("animation: {undo}");
                    }
                    live.show_message(format!("animation: {e:#}"));
                }
            }
        }
        let window = (extent.width, extent.height);
        if window != (live.renderer.width, live.renderer.height) && live.refused_size != Some(window) {
            let camera = live.orbit.camera(&self.settings, aspect);
            // Built beside the old renderer, which stays if the new size cannot be built: it
            // renders with the window's aspect and the present scales its image to the window.
            match build(&live.ctx, &self.content, &self.settings, &camera, extent.width, extent.height) {
                Ok(renderer) => {
                    drop(std::mem::replace(&mut live.renderer, renderer));
                    live.refused_size = None;
                    log::info!("renderer resized to {}x{}", extent.width, extent.height);
                }
                Err(e) => {
                    live.refused_size = Some(window);
                    let (w, h) = (live.renderer.width, live.renderer.height);
                    live.show_message(format!("window {}x{}: {e:#}; showing the {w}x{h} frame scaled", extent.width, extent.height));
                }
            }
        }
        if live.rotate_light {
            let turn = glam::Quat::from_rotation_y(LIGHT_DEGREES_PER_FRAME.to_radians());
            let direction = (turn * glam::Vec3::from(self.settings.light_direction)).to_array();
            // A turn keeps the length, so the direction stays within its bounds.
            if let Err(e) = self.settings.edit(|d| d.light_direction = direction) {
                log::warn!("light rotation: {e}");
                live.rotate_light = false;
            }
        }
        let camera = live.orbit.camera(&self.settings, aspect);
        let screenshot = std::mem::take(&mut live.screenshot);
        let submission = if live.panel && live.profile_passes { Submission::PerPass } else { Submission::Single };
        let output = if self.settings.renderer == RendererKind::Reference {
            let output = reference::frame(&mut live.reference, &self.content, &self.settings, &camera, &mut live.renderer, screenshot)?;
            live.stats.reference_samples = live.reference.as_ref().map(|v| (v.samples(), self.settings.reference_samples));
            output
        } else {
            live.reference = None;
            live.stats.reference_samples = None;
            live.renderer.render(&self.settings, &camera, submission, screenshot)?
        };
        live.stats.record(&output, live.renderer.memory());
        if screenshot {
            let pixels = output.pixels.as_deref().context("the screenshot frame was not read back")?;
            let path = screenshot_path();
            crate::image_io::write_png(&path, live.renderer.width, live.renderer.height, pixels)?;
            println!("vkhr: saved {}", path.display());
        }
        let renderer = &mut live.renderer;
        let Some(mut ui) = ui_output else {
            if live.swapchain.present(size, |cmd| renderer.output_for_transfer(cmd), None)? == Presented::Shown {
                live.presented();
            }
            return Ok(());
        };
        let gui = &mut live.gui;
        // Taken out first: egui asserts that no delta is dropped unapplied, errors included.
        let set: Vec<_> = ui.textures_delta.set.drain().collect();
        let free: Vec<_> = ui.textures_delta.free.drain().collect();
        // egui 0.36: several deltas per texture, applied in order.
        for (id, deltas) in &set {
            for delta in deltas {
                // The painter records from our pool and submits to our queue: hold both locks.
                let ctx = &live.ctx;
                ctx.with_queue(|queue| ctx.command_pool.with_lock(|pool| gui.painter.set_texture(queue, pool, *id, delta)))
                    .context("panel texture upload")?;
            }
        }
        let primitives = gui.ctx.tessellate(ui.shapes, ui.pixels_per_point);
        let ppp = ui.pixels_per_point;
        let mut draw = |cmd: ash::vk::CommandBuffer, extent: ash::vk::Extent2D| -> Result<()> {
            gui.painter.cmd_draw(cmd, extent, ppp, &primitives).context("drawing the panel")
        };
        let presented = live.swapchain.present(size, |cmd| renderer.output_for_transfer(cmd), Some(&mut draw))?;
        if presented == Presented::Shown {
            live.presented();
        }
        for id in &free {
            live.gui.painter.free_texture(*id).context("freeing a panel texture")?;
        }
        Ok(())
    }
}

impl Live {
    /// Fullscreen (borderless) or windowed, as `toggles.fullscreen` says.
    fn set_fullscreen(&mut self) {
        let wanted = self.toggles.fullscreen.then_some(Fullscreen::Borderless(None));
        self.window.set_fullscreen(wanted);
    }

    /// Count a presented frame: its time since the last one, memory at frame 100.
    fn presented(&mut self) {
        self.frames += 1;
        let now = std::time::Instant::now();
        if let Some(last) = self.last_present.replace(now) {
            self.frame_times.push((now - last).as_secs_f32() * 1000.0);
        }
        if self.frames == 100 {
            self.resident_at_100 = crate::soak::resident_kib().ok();
        }
    }

    /// The line printed when `--frames` ends the viewer: frame times and memory.
    fn summary(&self) -> String {
        // The first frames compile shaders on a CPU driver: both figures count from frame 10
        // (from the first frame in a shorter run).
        let skip = if self.frame_times.len() > 9 { 9 } else { 0 };
        let mut times = self.frame_times[skip..].to_vec();
        times.sort_by(f32::total_cmp);
        let median = times.get(times.len() / 2).copied().unwrap_or(0.0);
        let worst = times.last().copied().unwrap_or(0.0);
        let resident = |kib: Option<u64>| kib.map_or("?".to_string(), |k| format!("{:.1}", k as f64 / 1024.0));
        format!(
            "vkhr: viewer presented {} frames: median {median:.1} ms, worst {worst:.1} ms (from frame 10); resident memory {} MiB at frame 100, {} MiB at the end",
            self.frames,
            resident(self.resident_at_100),
            resident(crate::soak::resident_kib().ok())
        )
    }
}

impl ApplicationHandler for Viewer {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.live.is_some() || self.error.is_some() {
            return;
        }
        match self.start(event_loop) {
            Ok(live) => {
                live.window.request_redraw();
                self.live = Some(live);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(live) = self.live.as_mut() else { return };
        // The panel sees events first; what it uses does not reach the shortcuts or the orbit.
        let (mut egui_keys, mut egui_pointer) = (false, false);
        if live.panel {
            let response = live.gui.state.on_window_event(&live.window, &event);
            egui_keys = response.consumed || live.gui.wants_keyboard();
            egui_pointer = live.gui.wants_pointer();
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::DroppedFile(path) => self.load(path.display().to_string()),
            WindowEvent::Resized(_) => {
                if let Some(live) = self.live.as_mut() {
                    live.resized = true;
                }
            }
            WindowEvent::KeyboardInput { event, .. }
                if event.state == ElementState::Pressed && !event.repeat && !egui_keys => {
                    if let Some(code) = shortcut(&event.logical_key, event.physical_key) {
                        self.key(event_loop, code);
                    }
                }
            WindowEvent::MouseInput { state, button, .. } => {
                let live = self.live.as_mut().unwrap();
                let down = state == ElementState::Pressed;
                if down && egui_pointer {
                    // A press on the panel: no orbit or pan (releases always count).
                    return;
                }
                match button {
                    MouseButton::Left => live.left = down,
                    MouseButton::Middle => live.middle = down,
                    _ => {}
                }
            }
            WindowEvent::CursorLeft { .. } => {
                let live = self.live.as_mut().unwrap();
                live.cursor = None;
            }
            WindowEvent::CursorMoved { position, .. } => {
                let fov = self.settings.fov;
                let live = self.live.as_mut().unwrap();
                if let Some((x, y)) = live.cursor {
                    let (dx, dy) = ((position.x - x) as f32, (position.y - y) as f32);
                    if live.left {
                        live.orbit.rotate(dx, dy);
                        let (yaw, pitch) = (live.orbit.yaw, live.orbit.pitch);
                        // The orbit keeps yaw in [0, 360) and pitch within ±89: always valid.
                        if let Err(e) = self.settings.edit(|d| (d.camera_yaw, d.camera_pitch) = (yaw, pitch)) {
                            log::warn!("orbit: {e}");
                        }
                    } else if live.middle {
                        live.orbit.pan_by(dx, dy, fov, live.renderer.height);
                    }
                }
                live.cursor = Some((position.x, position.y));
            }
            WindowEvent::MouseWheel { .. } if egui_pointer => {}
            WindowEvent::MouseWheel { delta, .. } => {
                let live = self.live.as_mut().unwrap();
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                live.orbit.zoom(lines);
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.frame() {
                    self.fail(event_loop, e);
                    return;
                }
                if let Some(live) = &self.live {
                    if self.cli.frames.is_some_and(|n| live.frames >= n as u64) {
                        println!("{}", live.summary());
                        event_loop.exit();
                        return;
                    }
                    live.window.request_redraw();
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(live) = &self.live {
            live.window.request_redraw();
        }
    }
}

/// The shortcut a key press stands for, by the character it types in the user's layout (S is
/// the key that types "s", wherever it lies); keys that type nothing (Esc, F11) by their name.
/// The physical key only when the layout gives neither.
fn shortcut(logical: &Key, physical: PhysicalKey) -> Option<KeyCode> {
    match logical {
        Key::Character(text) => match text.to_lowercase().as_str() {
            "q" => Some(KeyCode::KeyQ),
            "s" => Some(KeyCode::KeyS),
            "t" => Some(KeyCode::KeyT),
            "l" => Some(KeyCode::KeyL),
            "u" => Some(KeyCode::KeyU),
            "r" => Some(KeyCode::KeyR),
            _ => None,
        },
        Key::Named(NamedKey::Escape) => Some(KeyCode::Escape),
        Key::Named(NamedKey::F11) => Some(KeyCode::F11),
        Key::Named(_) => None,
        _ => match physical {
            PhysicalKey::Code(code) => Some(code),
            PhysicalKey::Unidentified(_) => None,
        },
    }
}

/// Where R reads the shaders: `VKHR_SHADERS`, else `./shaders` if it is a folder, else the
/// source tree's `shaders/`.
pub fn shader_dir() -> PathBuf {
    if let Some(dir) = std::env::var_os("VKHR_SHADERS") {
        return PathBuf::from(dir);
    }
    let local = std::path::Path::new("shaders");
    if local.is_dir() {
        return local.to_path_buf();
    }
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/shaders"))
}

/// `vkhr-YYYYMMDD-HHMMSS-mmm.png` (UTC) in the current directory.
pub fn screenshot_path() -> PathBuf {
    let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).unwrap_or_default();
    PathBuf::from(screenshot_name(now.as_millis() as u64))
}

/// The screenshot file name for a time in milliseconds since 1970 (UTC).
pub fn screenshot_name(unix_ms: u64) -> String {
    let (secs, ms) = (unix_ms / 1000, unix_ms % 1000);
    let (days, rest) = ((secs / 86_400) as i64, secs % 86_400);
    let (hh, mm, ss) = (rest / 3600, (rest / 60) % 60, rest % 60);
    // Days to a civil date (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + if month <= 2 { 1 } else { 0 };
    format!("vkhr-{year:04}{month:02}{day:02}-{hh:02}{mm:02}{ss:02}-{ms:03}.png")
}

#[cfg(test)]
mod tests {
    #[test]
    fn shortcuts_follow_the_character_a_key_types() {
        use super::{shortcut, Key, KeyCode, NamedKey, PhysicalKey};
        let elsewhere = PhysicalKey::Code(KeyCode::Digit1);
        assert_eq!(shortcut(&Key::Character("s".into()), elsewhere), Some(KeyCode::KeyS));
        assert_eq!(shortcut(&Key::Character("Q".into()), elsewhere), Some(KeyCode::KeyQ));
        assert_eq!(shortcut(&Key::Character("a".into()), PhysicalKey::Code(KeyCode::KeyQ)), None);
        assert_eq!(shortcut(&Key::Named(NamedKey::Escape), elsewhere), Some(KeyCode::Escape));
        assert_eq!(shortcut(&Key::Named(NamedKey::Enter), elsewhere), None);
    }

    #[test]
    fn display_reasons_lose_the_source_location() {
        let text = "os error at /x/winit-0.30.13/src/platform_impl/linux/mod.rs:788: Failed to open connection to X server";
        assert_eq!(super::display_reason(text), "Failed to open connection to X server");
        assert_eq!(super::display_reason("something else"), "something else");
    }

    #[test]
    fn screenshot_names_are_utc_dates() {
        assert_eq!(super::screenshot_name(0), "vkhr-19700101-000000-000.png");
        // 2024-02-29 13:45:07.089 UTC
        assert_eq!(super::screenshot_name(1_709_214_307_089), "vkhr-20240229-134507-089.png");
    }
}
