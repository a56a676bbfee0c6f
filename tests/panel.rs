//! The settings panel, headless with egui_kittest: controls found by their labels (the
//! settings' names), changed, and the `RenderSettings` checked; then the next frame (a real
//! frame on lavapipe with validation) differs.

mod common;

use common::kittest::set_value;

use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use vkhr::hair;
use vkhr::settings::{RenderSettings, RendererKind, ShadowMode};
use vkhr::viewer::panel::{settings_panel, PanelStats};

#[derive(Default)]
struct State {
    settings: RenderSettings,
    stats: PanelStats,
    changed: Vec<&'static str>,
}

fn harness(settings: RenderSettings) -> Harness<'static, State> {
    let state = State { settings, ..Default::default() };
    Harness::builder().with_size((460.0, 1800.0)).build_ui_state(
        |ui, s: &mut State| {
            let changed = settings_panel(ui, &mut s.settings, &s.stats);
            s.changed.extend(changed);
        },
        state,
    )
}

#[test]
fn controls_found_by_name_edit_the_settings() {
    let mut h = harness(RenderSettings::default());
    h.run();
    assert!(h.state().changed.is_empty(), "showing the panel changed {:?}", h.state().changed);

    // Checkbox.
    h.get_by_role_and_label(Role::CheckBox, "antialiasing").click();
    h.run();
    assert!(!h.state().settings.antialiasing);
    assert_eq!(h.state().changed, vec!["antialiasing"]);

    // Combo: open it, pick an entry.
    h.get_by_role_and_label(Role::ComboBox, "renderer").click();
    h.run();
    h.get_by_label("raymarch").click();
    h.run();
    assert_eq!(h.state().settings.renderer, RendererKind::Raymarch);

    // Slider.
    set_value(&mut h, "k_buffer", 4.0);
    assert_eq!(h.state().settings.k_buffer, 4);
    set_value(&mut h, "hair_alpha", 0.25);
    assert_eq!(h.state().settings.hair_alpha, 0.25);

    // A closed section opens; its combo edits the setting.
    h.get_by_label("Shadows & AO").click();
    h.run();
    h.get_by_role_and_label(Role::ComboBox, "shadows").click();
    h.run();
    h.get_by_label("volume").click();
    h.run();
    assert_eq!(h.state().settings.shadows, ShadowMode::Volume);

    // A value `set` refuses never reaches the settings (volume_resolution 1..3 is invalid).
    h.get_by_label("Volume").click();
    h.run();
    set_value(&mut h, "volume_resolution", 2.0);
    assert_eq!(h.state().settings.volume_resolution, 0);
    set_value(&mut h, "volume_resolution", 64.0);
    assert_eq!(h.state().settings.volume_resolution, 64);

    // Whatever the panel did, the result is what the CLI would accept.
    let s = h.state().settings.clone();
    let mut again = RenderSettings::default();
    for name in RenderSettings::names() {
        again.set(name, &s.get(name).unwrap()).unwrap();
    }
    assert_eq!(again, s);
}

/// Panel edits are typed and checked like any other: one that breaks a rule between settings
/// (lod_near must stay below lod_far) is refused until the other setting makes room.
#[test]
fn an_edit_that_breaks_a_rule_between_settings_is_refused() {
    let mut h = harness(RenderSettings::default());
    h.run();
    set_value(&mut h, "lod_near", 18.0);
    assert_eq!(h.state().settings.lod_near, 8.0, "lod_near went past lod_far (16)");
    assert!(h.state().changed.is_empty(), "{:?}", h.state().changed);
    set_value(&mut h, "lod_far", 20.0);
    set_value(&mut h, "lod_near", 18.0);
    assert_eq!((h.state().settings.lod_near, h.state().settings.lod_far), (18.0, 20.0));
    assert_eq!(h.state().changed, vec!["lod_far", "lod_near"]);
}

#[test]
fn auto_checkboxes_switch_between_auto_and_a_value() {
    let mut h = harness(RenderSettings::default());
    h.run();
    h.get_by_label("Material & light").click();
    h.run();
    h.get_by_role_and_label(Role::CheckBox, "specular_exponent auto").click();
    h.run();
    assert_eq!(h.state().settings.specular_exponent, Some(80.0));
    set_value(&mut h, "specular_exponent", 20.0);
    assert_eq!(h.state().settings.specular_exponent, Some(20.0));
    h.get_by_role_and_label(Role::CheckBox, "hair_color auto").click();
    h.run();
    assert!(h.state().settings.hair_color.is_some());
    h.get_by_role_and_label(Role::CheckBox, "hair_color auto").click();
    h.run();
    assert_eq!(h.state().settings.hair_color, None);
}

#[test]
fn values_outside_the_sliders_are_left_alone() {
    // strand_width 20 is valid for the CLI but beyond the slider's range: showing it keeps it.
    let mut s = RenderSettings::default();
    s.set("strand_width", "20").unwrap();
    let mut h = harness(s.clone());
    h.run();
    assert_eq!(h.state().settings, s);
}

#[test]
fn the_next_frame_differs_after_a_panel_edit() {
    let before = RenderSettings::default();
    let mut h = harness(before.clone());
    h.run();
    h.get_by_role_and_label(Role::CheckBox, "transparency").click();
    h.run();
    set_value(&mut h, "strand_width", 3.0);
    let after = h.state().settings.clone();
    assert!(!after.transparency && after.strand_width == 3.0);

    let (style, _) = hair::load("builtin:curly").unwrap();
    let frames = common::render_many(&style, &[before, after], 96, 64, None);
    let differing = frames[0].pixels.chunks_exact(4).zip(frames[1].pixels.chunks_exact(4)).filter(|(a, b)| a != b).count();
    assert!(differing > 96 * 64 / 50, "only {differing} pixels differ after the edit");
}

#[test]
fn typing_a_value_takes_the_keyboard_from_the_shortcuts() {
    let mut h = harness(RenderSettings::default());
    h.run();
    assert!(!h.ctx.egui_wants_keyboard_input());
    // Clicking a checkbox or a combo keeps the shortcuts working.
    h.get_by_role_and_label(Role::CheckBox, "antialiasing").click();
    h.run();
    assert!(!h.ctx.egui_wants_keyboard_input(), "a clicked checkbox took the keyboard");
    // A click on a slider's value box starts editing it as text: the viewer then ignores its
    // shortcuts (it asks `egui_wants_keyboard_input`), so typing "s" saves no screenshot.
    let value = h.get_all_by_role(Role::SpinButton).find(|n| n.value().as_deref() == Some("16")).expect("k_buffer's value box");
    value.click();
    h.run();
    assert!(h.ctx.egui_wants_keyboard_input(), "editing a value does not take the keyboard");
    h.key_press(egui::Key::Backspace);
    h.key_press(egui::Key::Backspace);
    h.run();
    h.get_all_by_role(Role::SpinButton).next().unwrap().type_text("8");
    h.key_press(egui::Key::Enter);
    h.run();
    assert_eq!(h.state().settings.k_buffer, 8);
}

#[test]
fn a_message_shows_at_the_top_of_the_panel() {
    let mut h = harness(RenderSettings::default());
    h.run();
    assert!(h.query_by_label_contains("composite.comp:37").is_none());
    h.state_mut().stats.message = Some("shaders/composite/composite.comp:37: error: syntax error".into());
    h.run();
    let message = h.get_by_label_contains("composite.comp:37");
    let antialiasing = h.get_by_role_and_label(Role::CheckBox, "antialiasing");
    assert!(message.rect().top() < antialiasing.rect().top(), "the message is not above the controls");
}

#[test]
fn the_scene_picker_lists_the_shipped_scenes_and_returns_the_one_picked() {
    use vkhr::viewer::panel::{scene_choices, scene_picker};
    let choices = scene_choices("builtin:straight");
    assert_eq!(&choices[..3], ["builtin:straight", "builtin:curly", "builtin:fur"]);
    for scene in ["head.ron", "pair.ron", "crowd.ron"] {
        assert!(choices.iter().any(|c| c.ends_with(scene)), "{scene} is not offered: {choices:?}");
    }
    // An input outside the list is offered too (it is what is on show).
    assert!(scene_choices("/elsewhere/own.hair").contains(&"/elsewhere/own.hair".to_string()));

    #[derive(Default)]
    struct Picker {
        current: String,
        choices: Vec<String>,
        picked: Vec<String>,
    }
    let state = Picker { current: "builtin:straight".into(), choices, picked: Vec::new() };
    let mut h = Harness::builder().with_size((460.0, 600.0)).build_ui_state(
        |ui, s: &mut Picker| {
            if let Some(p) = scene_picker(ui, &s.current, &s.choices) {
                s.picked.push(p);
            }
        },
        state,
    );
    h.run();
    assert!(h.state().picked.is_empty(), "showing the picker picked something");
    h.get_by_role_and_label(Role::ComboBox, "scene").click();
    h.run();
    h.get_by_label("pair.ron").click();
    h.run();
    let picked = &h.state().picked;
    assert_eq!(picked.len(), 1, "{picked:?}");
    assert!(picked[0].ends_with("pair.ron"), "{picked:?}");
    // What it returns loads as the command line would load it.
    let loaded = vkhr::input::load_input(&picked[0]).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded.styles.len(), 2);
}

#[derive(Default)]
struct ActionsState {
    toggles: vkhr::viewer::actions::WindowToggles,
    pressed: Vec<vkhr::viewer::actions::PanelAction>,
}

#[test]
fn the_panel_has_the_reference_programs_buttons_and_a_help_window() {
    use vkhr::viewer::actions::{actions_bar, help_window, PanelAction, HELP};
    let state = ActionsState { toggles: vkhr::viewer::actions::WindowToggles { vsync: true, ..Default::default() }, ..Default::default() };
    let mut h = Harness::builder().with_size((460.0, 600.0)).build_ui_state(
        |ui, s: &mut ActionsState| {
            let pressed = actions_bar(ui, &mut s.toggles);
            s.pressed.extend(pressed);
            help_window(ui.ctx(), &mut s.toggles.help);
        },
        state,
    );
    h.run();
    assert!(h.state().pressed.is_empty());
    for (label, action) in [
        ("Take Screenshot", PanelAction::Screenshot),
        ("Toggle Renderer", PanelAction::ToggleRenderer),
        ("Recompile Shaders", PanelAction::RecompileShaders),
        ("Profiler CSV snapshot", PanelAction::ProfilerSnapshot),
    ] {
        h.get_by_role_and_label(Role::Button, label).click();
        h.run();
        assert_eq!(h.state_mut().pressed.pop(), Some(action), "{label}");
    }
    h.get_by_role_and_label(Role::CheckBox, "VSync").click();
    h.run();
    assert!(!h.state().toggles.vsync);
    assert_eq!(h.state_mut().pressed.pop(), Some(PanelAction::VsyncChanged));
    h.get_by_role_and_label(Role::CheckBox, "Fullscreen").click();
    h.run();
    assert!(h.state().toggles.fullscreen);
    assert_eq!(h.state_mut().pressed.pop(), Some(PanelAction::FullscreenChanged));
    // Help opens a window that lists every key.
    assert!(h.query_by_label("recompile the shaders from shaders/").is_none());
    h.get_by_label("Help").click();
    h.run();
    assert!(h.state().toggles.help);
    for (key, what) in HELP {
        assert!(h.query_by_label(what).is_some(), "the help lacks {key}");
    }
}
