//! The panel's buttons and window toggles, the reference program's set (REFERENCE.md §2):
//! Take Screenshot (S), Toggle Renderer (T), Recompile Shaders (R), VSync, Fullscreen (F11),
//! a Help window of the keys and mouse, and a CSV snapshot of the profiler's last frames.
//! Pure UI, no GPU: the viewer carries out what `actions_bar` returns, as it does the keys.

use egui::Ui;
use std::collections::VecDeque;

/// Frames a profiler snapshot holds (the most recent).
pub const PROFILER_SNAPSHOT_FRAMES: usize = 60;

/// What a button asks the viewer to do this frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PanelAction {
    Screenshot,
    ToggleRenderer,
    RecompileShaders,
    ProfilerSnapshot,
    /// The VSync checkbox changed (the new state is in `WindowToggles::vsync`).
    VsyncChanged,
    /// The Fullscreen checkbox changed (the new state is in `WindowToggles::fullscreen`).
    FullscreenChanged,
    /// The scene panel's "Save scene".
    SaveScene,
}

/// The window's state the panel shows and edits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WindowToggles {
    pub vsync: bool,
    pub fullscreen: bool,
    /// The Help window is open.
    pub help: bool,
}

/// The keys and mouse, as the Help window lists them.
pub const HELP: &[(&str, &str)] = &[
    ("left drag", "orbit the camera"),
    ("middle drag", "pan"),
    ("wheel", "zoom"),
    ("S", "take a screenshot (vkhr-DATE.png in the working directory)"),
    ("T", "toggle between the current and the previous renderer"),
    ("R", "recompile the shaders from shaders/"),
    ("L", "rotate the light"),
    ("U", "show or hide this panel"),
    ("F11", "fullscreen"),
    ("Q, Esc", "quit"),
    ("drop a file", "load a .hair, .tfx, .tfxproj or .ron"),
];

/// The buttons and toggles, in one block at the top of the panel.
pub fn actions_bar(ui: &mut Ui, toggles: &mut WindowToggles) -> Vec<PanelAction> {
    let mut actions = Vec::new();
    ui.horizontal_wrapped(|ui| {
        if ui.button("Take Screenshot").on_hover_text("The same file as S").clicked() {
            actions.push(PanelAction::Screenshot);
        }
        if ui.button("Toggle Renderer").on_hover_text("T: the current and the previous renderer").clicked() {
            actions.push(PanelAction::ToggleRenderer);
        }
        if ui.button("Recompile Shaders").on_hover_text("R: rebuild every pipeline from shaders/").clicked() {
            actions.push(PanelAction::RecompileShaders);
        }
        if ui
            .button("Profiler CSV snapshot")
            .on_hover_text(format!("The last {PROFILER_SNAPSHOT_FRAMES} frames' per-pass GPU ms, as CSV in the benchmark's columns"))
            .clicked()
        {
            actions.push(PanelAction::ProfilerSnapshot);
        }
    });
    ui.horizontal(|ui| {
        if ui.checkbox(&mut toggles.vsync, "VSync").on_hover_text("Wait for vertical blank (FIFO); off: IMMEDIATE or MAILBOX").changed() {
            actions.push(PanelAction::VsyncChanged);
        }
        if ui.checkbox(&mut toggles.fullscreen, "Fullscreen").on_hover_text("F11").changed() {
            actions.push(PanelAction::FullscreenChanged);
        }
        ui.toggle_value(&mut toggles.help, "Help");
    });
    actions
}

/// The Help window (while `open`): every key and mouse control.
pub fn help_window(ctx: &egui::Context, open: &mut bool) {
    egui::Window::new("vkhr help").open(open).resizable(false).show(ctx, |ui| {
        egui::Grid::new("keys").striped(true).show(ui, |ui| {
            for (key, what) in HELP {
                ui.strong(*key);
                ui.label(*what);
                ui.end_row();
            }
        });
    });
}

/// The profiler's last `PROFILER_SNAPSHOT_FRAMES` frames as CSV: a frame index, the frame's
/// GPU ms, then one `<pass> (ms)` column per pass (the benchmark's per-pass columns), in the
/// order the passes first appear; a pass a frame did not run is empty.
pub fn profiler_csv(history: &VecDeque<Vec<(&'static str, f64)>>) -> String {
    let frames: Vec<&Vec<(&'static str, f64)>> = history.iter().skip(history.len().saturating_sub(PROFILER_SNAPSHOT_FRAMES)).collect();
    let mut passes: Vec<&'static str> = Vec::new();
    for frame in &frames {
        for (name, _) in frame.iter() {
            if !passes.contains(name) {
                passes.push(name);
            }
        }
    }
    let mut csv = String::from("Frame,Total Frame Time");
    for name in &passes {
        csv.push_str(&format!(",{name} (ms)"));
    }
    csv.push('\n');
    for (i, frame) in frames.iter().enumerate() {
        let total: f64 = frame.iter().map(|(_, ms)| ms).sum();
        csv.push_str(&format!("{i},{total:.3}"));
        for name in &passes {
            match frame.iter().find(|(n, _)| n == name) {
                Some((_, ms)) => csv.push_str(&format!(",{ms:.3}")),
                None => csv.push(','),
            }
        }
        csv.push('\n');
    }
    csv
}

/// The snapshot's file name for a time in milliseconds since 1970 (UTC), beside the
/// screenshots: `vkhr-profile-DATE.csv`.
pub fn profiler_csv_name(unix_ms: u64) -> String {
    super::screenshot_name(unix_ms).replacen("vkhr-", "vkhr-profile-", 1).replace(".png", ".csv")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_snapshot_keeps_the_last_frames_in_benchmark_columns() {
        let mut history = VecDeque::new();
        for f in 0..100 {
            let mut frame = vec![("strands", f as f64), ("composite", 0.5)];
            if f % 2 == 0 {
                frame.insert(0, ("shadow_map", 2.0));
            }
            history.push_back(frame);
        }
        let csv = profiler_csv(&history);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 1 + PROFILER_SNAPSHOT_FRAMES);
        assert_eq!(lines[0], "Frame,Total Frame Time,shadow_map (ms),strands (ms),composite (ms)");
        // Frame 40 of 100 comes first (strands 40 ms, a shadow map on even frames only).
        assert_eq!(lines[1], "0,42.500,2.000,40.000,0.500");
        assert_eq!(lines[2], "1,41.500,,41.000,0.500");
        assert_eq!(profiler_csv_name(0), "vkhr-profile-19700101-000000-000.csv");
    }
}
