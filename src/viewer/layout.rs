//! The viewer's egui windows in one place: settings (left, with the buttons, the scene picker
//! and the scene panel) and the frame's figures with the per-pass plot (top right, sized to
//! show all of it). Pure UI: the viewer and the tests run the same layout.

use super::actions::{self, PanelAction, WindowToggles};
use super::hierarchy::{self, CameraView, SceneEdits, StyleFacts};
use super::panel::{self, PanelStats};
use crate::scene::SceneFile;
use crate::settings::RenderSettings;

/// Width of each window, in points.
pub const WINDOW_WIDTH: f32 = 300.0;

/// What the windows show and edit.
pub struct PanelInputs<'a> {
    pub settings: &'a mut RenderSettings,
    pub stats: &'a PanelStats,
    /// The per-pass timing checkbox.
    pub profile: &'a mut bool,
    /// The INPUT on show, and what the scene picker offers.
    pub current: &'a str,
    pub scenes: &'a [String],
    pub toggles: &'a mut WindowToggles,
    pub scene: &'a mut SceneFile,
    pub camera: &'a mut CameraView,
    pub facts: &'a [StyleFacts],
    /// The scene's bounding radius (sizes the translation sliders).
    pub extent: f32,
}

/// What the windows asked for this frame.
#[derive(Debug, Default)]
pub struct PanelOutputs {
    /// Settings that changed (already applied to `settings`).
    pub changed: Vec<&'static str>,
    pub picked: Option<String>,
    pub pressed: Vec<PanelAction>,
    pub scene: SceneEdits,
}

pub fn windows(ctx: &egui::Context, input: PanelInputs) -> PanelOutputs {
    let mut out = PanelOutputs::default();
    let screen = ctx.content_rect();
    egui::Window::new("vkhr settings")
        .default_pos([8.0, 8.0])
        .default_width(WINDOW_WIDTH)
        .default_height((screen.height() - 40.0).max(120.0))
        .show(ctx, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                out.pressed = actions::actions_bar(ui, input.toggles);
                out.picked = panel::scene_picker(ui, input.current, input.scenes);
                ui.checkbox(input.profile, "per-pass timing").on_hover_text(
                    "Submit each pass on its own: exact per-pass GPU times on lavapipe, \
                     where the split inside one submission is not (slower frames)",
                );
                egui::CollapsingHeader::new("Scene").show(ui, |ui| {
                    out.scene = hierarchy::scene_panel(ui, input.scene, input.camera, input.facts, input.extent);
                });
                out.changed = panel::settings_panel(ui, input.settings, input.stats);
            });
        });
    egui::Window::new("vkhr frame")
        .anchor(egui::Align2::RIGHT_TOP, [-8.0, 8.0])
        .default_width(WINDOW_WIDTH)
        .resizable(false)
        .show(ctx, |ui| panel::stats_panel(ui, input.stats));
    actions::help_window(ctx, &mut input.toggles.help);
    out
}
