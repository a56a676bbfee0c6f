//! The settings panel (egui): every control edits the same `RenderSettings` that `--set` and
//! scene files use, under the same names. Pure UI, no GPU: `settings_panel` runs headless in
//! tests (egui_kittest) as well as in the viewer.
//!
//! The controls edit a copy (a `SettingsDraft`); a changed field reaches the real settings only
//! through a typed `RenderSettings::edit`, which checks it (and the settings as a whole), so the
//! panel can never produce settings that the CLI would refuse.

use crate::render::{FrameOutput, LodStats, PpllStats, VolumeStats};
use crate::settings::{
    LodMode, RaymarchResolution, RenderSettings, RendererKind, SettingValue, SettingsDraft, ShadingMode, ShadowMode, VolumeShading, Voxelization, WidthMode,
};
use egui::{Color32, ComboBox, Slider, SliderClamping, Ui};
use std::collections::VecDeque;

/// Frames of per-pass timings the plot shows.
pub const HISTORY_FRAMES: usize = 120;

/// What the stats section shows: the last frame's figures and recent pass timings.
#[derive(Clone, Debug, Default)]
pub struct PanelStats {
    pub frame_ms: f64,
    /// (pass, GPU ms) per frame, oldest first, at most `HISTORY_FRAMES`.
    pub history: VecDeque<Vec<(&'static str, f64)>>,
    pub ppll: Option<PpllStats>,
    pub volume: Option<VolumeStats>,
    pub lod: LodStats,
    /// GPU memory by resource, in bytes.
    pub memory: Vec<(&'static str, u64)>,
    /// An error to show at the top of the panel, in red: a shader reload (R) that did not
    /// compile, a dropped file that did not load. Cleared by the next success.
    pub message: Option<String>,
    /// The reference renderer's (samples per pixel so far, samples it converges at).
    pub reference_samples: Option<(u32, u32)>,
}

impl PanelStats {
    /// Take in one rendered frame and the renderer's memory.
    pub fn record(&mut self, output: &FrameOutput, memory: Vec<(&'static str, u64)>) {
        self.frame_ms = output.frame_ms;
        if self.history.len() == HISTORY_FRAMES {
            self.history.pop_front();
        }
        self.history.push_back(output.passes.clone());
        self.ppll = output.ppll;
        self.volume = output.volume;
        self.lod = output.lod.clone();
        self.memory = memory;
    }
}

/// What the scene picker offers: the built-in styles, then every `.ron` scene in
/// `./assets/scenes`, in the source tree's `assets/scenes` and beside `current` (if that is a
/// scene), and `current` itself. Paths as the command line would take them.
pub fn scene_choices(current: &str) -> Vec<String> {
    let mut choices: Vec<String> = crate::hair::procedural::NAMES.iter().map(|n| format!("builtin:{n}")).collect();
    let mut dirs = vec![std::path::PathBuf::from("assets/scenes"), std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes"))];
    if crate::input::is_scene(current) {
        if let Some(parent) = std::path::Path::new(current).parent() {
            dirs.push(parent.to_path_buf());
        }
    }
    let mut seen = std::collections::HashSet::new();
    for dir in dirs {
        let Ok(entries) = std::fs::read_dir(&dir) else { continue };
        let mut found: Vec<_> = entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("ron")))
            .collect();
        found.sort();
        for path in found {
            let key = path.canonicalize().unwrap_or_else(|_| path.clone());
            if seen.insert(key) {
                choices.push(path.display().to_string());
            }
        }
    }
    let current_known = choices.iter().any(|c| {
        c == current || std::path::Path::new(c).canonicalize().ok().is_some_and(|a| Some(a) == std::path::Path::new(current).canonicalize().ok())
    });
    if !current_known {
        choices.push(current.to_string());
    }
    choices
}

/// The scene picker: a combo box of `choices` showing `current`. Returns the one picked this
/// frame, if it differs from `current` (the caller loads it as it would a dropped file).
pub fn scene_picker(ui: &mut Ui, current: &str, choices: &[String]) -> Option<String> {
    let short = |c: &str| std::path::Path::new(c).file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_else(|| c.to_string());
    let mut picked = current.to_string();
    ComboBox::from_label("scene")
        .selected_text(short(current))
        .show_ui(ui, |ui| {
            for choice in choices {
                ui.selectable_value(&mut picked, choice.clone(), short(choice)).on_hover_text(choice);
            }
        })
        .response
        .on_hover_text("Load a built-in style or a scene from assets/scenes (as if dropped on the window)");
    (picked != current).then_some(picked)
}

/// The help text of a setting (from `RenderSettings::table()`), for hover text.
fn help(name: &str) -> String {
    RenderSettings::table()
        .into_iter()
        .find(|info| info.name == name)
        .map(|info| format!("{}\n{name}: {}, default {}", info.help, info.values(), info.default))
        .unwrap_or_default()
}

/// Names of the settings whose values differ, in declaration order.
pub fn changed(a: &SettingsDraft, b: &SettingsDraft) -> Vec<&'static str> {
    a.differences(b)
}

/// Draw the panel into `ui`; edits go into `settings` (only valid ones). Returns the names of
/// the settings that changed.
pub fn settings_panel(ui: &mut Ui, settings: &mut RenderSettings, stats: &PanelStats) -> Vec<&'static str> {
    if let Some(message) = &stats.message {
        ui.colored_label(Color32::from_rgb(255, 80, 80), message);
        ui.separator();
    }
    let mut next = settings.draft();
    controls(ui, &mut next);
    let mut applied = Vec::new();
    for name in changed(settings, &next) {
        // Typed: the control's value itself, checked like any other edit.
        match settings.edit(|d| {
            d.copy_from(name, &next);
        }) {
            Ok(()) => applied.push(name),
            Err(e) => log::debug!("panel: {e}"),
        }
    }
    applied
}

/// The frame's figures and the per-pass plot (the viewer shows them in a window of their own,
/// so that the plot is never scrolled out of sight).
pub fn stats_panel(ui: &mut Ui, stats: &PanelStats) {
    stats_section(ui, stats);
}

fn checkbox(ui: &mut Ui, value: &mut bool, name: &str) {
    ui.checkbox(value, name).on_hover_text(help(name));
}

/// An `auto` checkbox (None) and, unchecked, a slider starting from `manual`.
fn auto_slider_f32(ui: &mut Ui, value: &mut Option<f32>, manual: f32, range: std::ops::RangeInclusive<f32>, name: &str) {
    let mut auto = value.is_none();
    ui.checkbox(&mut auto, format!("{name} auto")).on_hover_text(help(name));
    if auto {
        *value = None;
    } else {
        let mut v = value.unwrap_or(manual);
        slider_f32(ui, &mut v, range, name);
        *value = Some(v);
    }
}

fn slider_f32(ui: &mut Ui, value: &mut f32, range: std::ops::RangeInclusive<f32>, name: &str) {
    // Clamp only what the user drags: a value from the CLI outside the range stays as it is.
    ui.add(Slider::new(value, range).text(name).clamping(SliderClamping::Edits)).on_hover_text(help(name));
}

fn slider_u32(ui: &mut Ui, value: &mut u32, range: std::ops::RangeInclusive<u32>, name: &str, log: bool) {
    ui.add(Slider::new(value, range).text(name).clamping(SliderClamping::Edits).logarithmic(log))
        .on_hover_text(help(name));
}

fn combo<T: SettingValue + PartialEq + Copy>(ui: &mut Ui, value: &mut T, options: &[T], name: &str) {
    ComboBox::from_label(name)
        .selected_text(value.show_setting())
        .show_ui(ui, |ui| {
            for &option in options {
                ui.selectable_value(value, option, option.show_setting());
            }
        })
        .response
        .on_hover_text(help(name));
}

fn vec3(ui: &mut Ui, value: &mut [f32; 3], range: std::ops::RangeInclusive<f32>, name: &str) {
    ui.horizontal(|ui| {
        for v in value.iter_mut() {
            ui.add(egui::DragValue::new(v).speed(0.01).range(range.clone()));
        }
        ui.label(name).on_hover_text(help(name));
    });
}

fn colour(ui: &mut Ui, value: &mut [f32; 3], name: &str) {
    ui.horizontal(|ui| {
        ui.color_edit_button_rgb(value).on_hover_text(help(name));
        ui.label(name).on_hover_text(help(name));
    });
}

fn controls(ui: &mut Ui, s: &mut SettingsDraft) {
    egui::CollapsingHeader::new("Renderer").default_open(true).show(ui, |ui| {
        combo(ui, &mut s.renderer, &[RendererKind::Raster, RendererKind::Raymarch, RendererKind::Hybrid, RendererKind::Reference], "renderer");
        slider_f32(ui, &mut s.lod_near, 0.0..=20.0, "lod_near");
        slider_f32(ui, &mut s.lod_far, 0.1..=50.0, "lod_far");
        combo(ui, &mut s.lod_mode, &[LodMode::Distance, LodMode::Coverage], "lod_mode");
        checkbox(ui, &mut s.lod_dither, "lod_dither");
        slider_u32(ui, &mut s.instances, 1..=256, "instances", true);
    });
    egui::CollapsingHeader::new("Strands").default_open(true).show(ui, |ui| {
        checkbox(ui, &mut s.antialiasing, "antialiasing");
        checkbox(ui, &mut s.transparency, "transparency");
        combo(ui, &mut s.width_mode, &[WidthMode::Pixels, WidthMode::World], "width_mode");
        slider_f32(ui, &mut s.strand_width, 0.1..=8.0, "strand_width");
        slider_f32(ui, &mut s.thickness_scale, 0.1..=10.0, "thickness_scale");
        slider_f32(ui, &mut s.strand_ratio, 0.01..=1.0, "strand_ratio");
        slider_f32(ui, &mut s.hair_alpha, 0.0..=1.0, "hair_alpha");
        slider_u32(ui, &mut s.k_buffer, 1..=64, "k_buffer", false);
        checkbox(ui, &mut s.strand_lod, "strand_lod");
        checkbox(ui, &mut s.segment_lod, "segment_lod");
        checkbox(ui, &mut s.column_lod, "column_lod");
        slider_f32(ui, &mut s.lod_layers, 1.0..=128.0, "lod_layers");
        checkbox(ui, &mut s.occlusion_culling, "occlusion_culling");
    });
    egui::CollapsingHeader::new("Shadows & AO").show(ui, |ui| {
        combo(ui, &mut s.shadows, &[ShadowMode::None, ShadowMode::Adsm, ShadowMode::Volume], "shadows");
        let mut sizes: Vec<u32> = (4..=13).map(|p| 1u32 << p).collect();
        if !sizes.contains(&s.shadow_map_size) {
            sizes.push(s.shadow_map_size);
            sizes.sort_unstable();
        }
        ComboBox::from_label("shadow_map_size")
            .selected_text(s.shadow_map_size.to_string())
            .show_ui(ui, |ui| {
                for size in sizes {
                    ui.selectable_value(&mut s.shadow_map_size, size, size.to_string());
                }
            })
            .response
            .on_hover_text(help("shadow_map_size"));
        auto_slider_f32(ui, &mut s.shadow_density, 2.0, 0.0..=1000.0, "shadow_density");
        // Odd tap counts only.
        ComboBox::from_label("shadow_kernel")
            .selected_text(s.shadow_kernel.to_string())
            .show_ui(ui, |ui| {
                for taps in (1..=15).step_by(2) {
                    ui.selectable_value(&mut s.shadow_kernel, taps, taps.to_string());
                }
            })
            .response
            .on_hover_text(help("shadow_kernel"));
        slider_f32(ui, &mut s.shadow_stride, 0.25..=16.0, "shadow_stride");
        checkbox(ui, &mut s.ambient_occlusion, "ambient_occlusion");
        slider_f32(ui, &mut s.ao_radius, 0.005..=0.5, "ao_radius");
    });
    egui::CollapsingHeader::new("Volume").show(ui, |ui| {
        combo(ui, &mut s.voxelization, &[Voxelization::Segments, Voxelization::Vertices], "voxelization");
        // 1..3 are refused by `set` (0 is automatic, else at least 4).
        slider_u32(ui, &mut s.volume_resolution, 0..=512, "volume_resolution", false);
        slider_u32(ui, &mut s.raymarch_steps, 0..=1024, "raymarch_steps", false);
        ui.label("0 = automatic").on_hover_text("volume_resolution and raymarch_steps: 0 picks them automatically");
        combo(ui, &mut s.volume_shading, &[VolumeShading::Lobes, VolumeShading::Axis], "volume_shading");
        combo(ui, &mut s.raymarch_resolution, &[RaymarchResolution::Auto, RaymarchResolution::Full, RaymarchResolution::Coarse], "raymarch_resolution");
        checkbox(ui, &mut s.empty_space_skipping, "empty_space_skipping");
        checkbox(ui, &mut s.transmittance_cache, "transmittance_cache");
        checkbox(ui, &mut s.early_termination, "early_termination");
        checkbox(ui, &mut s.animate, "animate");
        slider_f32(ui, &mut s.animation_amplitude, 0.0..=0.5, "animation_amplitude");
    });
    egui::CollapsingHeader::new("Material & light").show(ui, |ui| {
        let mut auto = s.hair_color.is_none();
        ui.horizontal(|ui| {
            ui.checkbox(&mut auto, "hair_color auto").on_hover_text(help("hair_color"));
            if !auto {
                let mut c = s.hair_color.unwrap_or([0.5, 0.35, 0.2]);
                ui.color_edit_button_rgb(&mut c).on_hover_text(help("hair_color"));
                ui.label("hair_color");
                s.hair_color = Some(c);
            }
        });
        if auto {
            s.hair_color = None;
        } else if s.hair_color.is_none() {
            s.hair_color = Some([0.5, 0.35, 0.2]);
        }
        auto_slider_f32(ui, &mut s.specular_exponent, 80.0, 0.0..=500.0, "specular_exponent");
        vec3(ui, &mut s.light_direction, -10.0..=10.0, "light_direction");
        vec3(ui, &mut s.light_intensity, 0.0..=10.0, "light_intensity");
        colour(ui, &mut s.background, "background");
        combo(
            ui,
            &mut s.shading,
            &[ShadingMode::KajiyaKay, ShadingMode::Occlusion, ShadingMode::Shadows, ShadingMode::Ao],
            "shading",
        );
    });
    egui::CollapsingHeader::new("Camera").show(ui, |ui| {
        slider_f32(ui, &mut s.fov, 5.0..=170.0, "fov");
        slider_f32(ui, &mut s.camera_yaw, 0.0..=360.0, "camera_yaw");
        slider_f32(ui, &mut s.camera_pitch, -89.0..=89.0, "camera_pitch");
    });
}

/// A distinct colour per pass (by position in the frame).
fn pass_colour(i: usize) -> Color32 {
    const PALETTE: [Color32; 10] = [
        Color32::from_rgb(230, 97, 1),
        Color32::from_rgb(94, 160, 230),
        Color32::from_rgb(120, 200, 90),
        Color32::from_rgb(220, 60, 120),
        Color32::from_rgb(240, 200, 60),
        Color32::from_rgb(160, 110, 230),
        Color32::from_rgb(60, 200, 190),
        Color32::from_rgb(200, 200, 200),
        Color32::from_rgb(250, 140, 140),
        Color32::from_rgb(140, 120, 80),
    ];
    PALETTE[i % PALETTE.len()]
}

fn megabytes(bytes: u64) -> String {
    format!("{:.1} MB", bytes as f64 / 1e6)
}

fn stats_section(ui: &mut Ui, stats: &PanelStats) {
    if let Some((done, target)) = stats.reference_samples {
        ui.label(format!("reference: {done} / {target} samples per pixel"));
        ui.label(format!("frame: {:.1} ms CPU", stats.frame_ms));
        return;
    }
    ui.label(format!("frame: {:.2} ms GPU", stats.frame_ms));
    pass_plot(ui, stats);
    match &stats.ppll {
        Some(p) => ui.label(format!("ppll: {} fragments / {} nodes", p.fragments, p.capacity)),
        None => ui.label("ppll: off"),
    };
    match &stats.volume {
        Some(v) => ui.label(format!(
            "volume: {}x{}x{}, {:.1} samples/ray (plain {})",
            v.resolution[0], v.resolution[1], v.resolution[2], v.samples_per_ray, v.plain_samples_per_ray
        )),
        None => ui.label("volume: unused"),
    };
    let levels: Vec<String> = stats.lod.levels.iter().take(8).map(|l| format!("{l:.2}")).collect();
    let more = if stats.lod.levels.len() > 8 { " …" } else { "" };
    ui.label(format!(
        "lod: [{}{more}] ({} raster, {} volume)",
        levels.join(", "),
        stats.lod.raster_instances,
        stats.lod.volume_instances
    ));
    let total: u64 = stats.memory.iter().map(|(_, b)| b).sum();
    egui::CollapsingHeader::new(format!("memory: {}", megabytes(total))).show(ui, |ui| {
        egui::Grid::new("memory").striped(true).show(ui, |ui| {
            for (name, bytes) in &stats.memory {
                ui.label(*name);
                ui.label(megabytes(*bytes));
                ui.end_row();
            }
        });
    });
}

/// Per-pass GPU ms over the recent frames: one line per pass, drawn with the painter.
fn pass_plot(ui: &mut Ui, stats: &PanelStats) {
    let Some(last) = stats.history.back() else {
        ui.label("no frames yet");
        return;
    };
    let names: Vec<&'static str> = last.iter().map(|(n, _)| *n).collect();
    let peak = stats.history.iter().flatten().map(|(_, ms)| *ms).fold(0.0f64, f64::max).max(1e-3);
    let width = ui.available_width().clamp(120.0, 400.0);
    let (rect, _) = ui.allocate_exact_size(egui::vec2(width, 80.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 2.0, Color32::from_black_alpha(120));
    let step = rect.width() / (HISTORY_FRAMES - 1) as f32;
    let start = HISTORY_FRAMES - stats.history.len();
    for (i, name) in names.iter().enumerate() {
        let points: Vec<egui::Pos2> = stats
            .history
            .iter()
            .enumerate()
            .map(|(f, passes)| {
                let ms = passes.iter().find(|(n, _)| n == name).map_or(0.0, |(_, ms)| *ms);
                let x = rect.left() + (start + f) as f32 * step;
                let y = rect.bottom() - (ms / peak) as f32 * (rect.height() - 2.0);
                egui::pos2(x, y)
            })
            .collect();
        painter.add(egui::Shape::line(points, egui::Stroke::new(1.5, pass_colour(i))));
    }
    painter.text(rect.left_top() + egui::vec2(2.0, 1.0), egui::Align2::LEFT_TOP, format!("{peak:.2} ms"), egui::FontId::monospace(10.0), Color32::WHITE);
    for (i, (name, ms)) in last.iter().enumerate() {
        ui.colored_label(pass_colour(i), format!("{name}: {ms:.2} ms"));
    }
}
