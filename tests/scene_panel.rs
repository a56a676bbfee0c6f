//! The viewer's scene panel (camera, light, per style and mesh transform and look, header
//! facts, Save scene), headless with egui_kittest; an edit renders differently on lavapipe,
//! and the saved RON loads to the same image. And the windows' layout at the default size
//! shows the whole per-pass plot.

mod common;

use common::kittest::set_value;

use egui::accesskit::Role;
use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use vkhr::render::SceneContent;
use vkhr::scene_edit::EditableScene;
use vkhr::settings::RenderSettings;
use vkhr::viewer::hierarchy::{scene_panel, CameraView, SceneEdits, StyleFacts};
use vkhr::viewer::scene_view;

const PAIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/pair.ron");

struct State {
    scene: EditableScene,
    camera: CameraView,
    facts: Vec<StyleFacts>,
    edits: Vec<SceneEdits>,
}

fn harness(scene: EditableScene, content: &SceneContent) -> Harness<'static, State> {
    let camera = CameraView { fov: 45.0, position: [0.0, 0.0, 100.0], look_at: [0.0; 3], distance: 4.0 };
    let state = State { scene, camera, facts: scene_view::facts(content), edits: Vec::new() };
    Harness::builder().with_size((460.0, 2400.0)).build_ui_state(
        |ui, s: &mut State| {
            let edits = scene_panel(ui, &mut s.scene.file, &mut s.camera, &s.facts, 20.0);
            s.edits.push(edits);
        },
        state,
    )
}

fn open(h: &mut Harness<'static, State>, header: &str) {
    h.get_by_label(header).click();
    h.run();
}

fn last(h: &Harness<'static, State>) -> SceneEdits {
    // The frame that took the event (kittest may run a settling frame after it).
    h.state().edits.iter().rev().copied().find(|e| *e != SceneEdits::default()).unwrap_or_default()
}

#[test]
fn scene_panel_edits_transforms_looks_camera_and_light_and_shows_each_styles_facts() {
    let scene = EditableScene::load(PAIR).unwrap();
    let content = scene.loaded().unwrap().prepare();
    let mut h = harness(scene, &content);
    h.run();
    assert!(h.state().edits.iter().all(|e| *e == SceneEdits::default()), "showing the panel edited something");

    open(&mut h, "hair[1] builtin:curly");
    // The header facts are the prepared style's.
    let f = scene_view::facts(&content)[1];
    let facts = format!("{} strands, {} vertices, {} segments, {:.1} MB", f.strands, f.vertices, f.segments, f.bytes as f64 / 1e6);
    assert!(h.query_by_label(&facts).is_some(), "no header facts {facts:?}");
    assert_eq!(f.strands, content.styles[1].hair.strands);

    set_value(&mut h, "hair[1] rotate_y", 90.0);
    assert_eq!(h.state().scene.file.hair[1].rotate_y, 90.0);
    assert!(last(&h).content);
    h.state_mut().edits.clear();

    set_value(&mut h, "hair[1] translate y", 3.5);
    assert_eq!(h.state().scene.file.hair[1].translate, [14.0, 3.5, 0.0]);
    assert!(last(&h).content);
    h.state_mut().edits.clear();

    // A look the entry does not own has no slider until its checkbox is on.
    assert!(h.query_by_role_and_label(Role::Slider, "hair[1] strand_ratio").is_none());
    h.get_by_role_and_label(Role::CheckBox, "hair[1] strand_ratio own").click();
    h.run();
    set_value(&mut h, "hair[1] strand_ratio", 0.25);
    assert_eq!(h.state().scene.file.hair[1].material.strand_ratio, Some(0.25));
    h.state_mut().edits.clear();

    set_value(&mut h, "camera fov", 30.0);
    assert_eq!(h.state().camera.fov, 30.0);
    assert!(last(&h).fov && !last(&h).content);
    h.state_mut().edits.clear();
    set_value(&mut h, "camera look_at x", 2.0);
    assert_eq!(h.state().camera.look_at, [2.0, 0.0, 0.0]);
    assert!(last(&h).camera);
    h.state_mut().edits.clear();

    open(&mut h, "Light");
    set_value(&mut h, "light position y", 40.0);
    assert!(matches!(h.state().scene.file.lights[0], vkhr::scene::Light::Point { position: [60.0, 40.0, -60.0], .. }));
    assert!(last(&h).light);
    h.state_mut().edits.clear();

    h.get_by_role_and_label(Role::Button, "Save scene").click();
    h.run();
    assert!(last(&h).save);
}

/// Render a content from a camera on a fresh renderer (validated).
fn render(content: &SceneContent, settings: &RenderSettings, camera: &vkhr::render::camera::Camera) -> Vec<u8> {
    common::render_scene(content, std::slice::from_ref(settings), camera, 256, 160).pop().unwrap().pixels
}

#[test]
fn an_edited_scene_renders_its_edits_and_saved_as_ron_loads_to_the_same_image() {
    let mut scene = EditableScene::load(PAIR).unwrap();
    let loaded = scene.loaded().unwrap();
    let settings = loaded.scene.as_ref().unwrap().settings.clone().validate().unwrap();
    let before = loaded.prepare();
    let aspect = 256.0 / 160.0;
    let orbit = scene_view::orbit_for(&before, &settings, None, aspect);
    let unedited = render(&before, &settings, &orbit.camera(&settings, aspect));

    // Edits as the panel makes them: a turn, a move, a colour, half the strands.
    let curly = &mut scene.file.hair[1];
    curly.rotate_y = 90.0;
    curly.translate[1] = 4.0;
    curly.material.color = Some([0.8, 0.2, 0.1]);
    curly.material.strand_ratio = Some(0.5);
    let content = scene.loaded().unwrap().prepare();
    assert_eq!(content.styles[1].hair.strands, before.styles[1].hair.strands / 2);
    let mut orbit = scene_view::orbit_for(&content, &settings, Some(3.0), aspect);
    orbit.pan = glam::Vec3::new(1.0, -0.5, 0.0);
    orbit.yaw = 200.0;
    let edited_camera = orbit.camera(&settings, aspect);
    let edited = render(&content, &settings, &edited_camera);
    let moved = common::mae(&unedited, &edited);
    assert!(moved > 1.0, "the edits changed the image by only {moved:.3} of 255");

    // Saved, then loaded as `vkhr saved.ron` loads it.
    let mut settings_now = settings.clone();
    settings_now.edit(|d| d.camera_yaw = orbit.yaw).unwrap();
    let desc = scene_view::camera_desc(&orbit, &content, &settings_now);
    let dir = std::env::temp_dir().join(format!("vkhr-scene-panel-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let saved = dir.join("saved.ron");
    std::fs::write(&saved, scene.to_ron(&settings_now, desc)).unwrap();
    let reloaded = vkhr::input::load_input(saved.to_str().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    let extras = reloaded.scene.clone().unwrap();
    let saved_settings = extras.settings.validate().unwrap();
    assert_eq!(saved_settings, settings_now);
    let again = reloaded.prepare();
    let camera = again.camera(&saved_settings, extras.camera_distance, aspect);
    for (a, b) in [(camera.eye, edited_camera.eye), (camera.target, edited_camera.target)] {
        assert!((a - b).length() < 1e-3 * orbit.radius, "camera {a} against {b}");
    }
    let loaded_image = render(&again, &saved_settings, &camera);
    let diff = common::mae(&edited, &loaded_image);
    assert!(diff < 0.02, "the saved scene renders {diff:.4} of 255 away from the edited one (edits moved it {moved:.2})");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_default_window_layout_shows_the_whole_per_pass_plot() {
    use vkhr::viewer::layout::{windows, PanelInputs};
    use vkhr::viewer::panel::PanelStats;
    struct Layout {
        settings: RenderSettings,
        stats: PanelStats,
        profile: bool,
        toggles: vkhr::viewer::actions::WindowToggles,
        scene: EditableScene,
        camera: CameraView,
    }
    let mut stats = PanelStats::default();
    let passes = ["animate", "voxelize", "shadow map", "clear", "strands", "raymarch", "resolve", "composite", "meshes", "present"];
    for f in 0..120 {
        stats.history.push_back(passes.iter().enumerate().map(|(i, p)| (*p, (i + 1) as f64 * (1.0 + f as f64 / 120.0))).collect());
    }
    let state = Layout {
        settings: RenderSettings::default(),
        stats,
        profile: false,
        toggles: Default::default(),
        scene: EditableScene::load("builtin:straight").unwrap(),
        camera: CameraView { fov: 45.0, position: [0.0, 0.0, 100.0], look_at: [0.0; 3], distance: 4.0 },
    };
    // The viewer's default window (1280x720).
    let mut h = Harness::builder().with_size((1280.0, 720.0)).build_ui_state(
        |ui, s: &mut Layout| {
            windows(
                ui.ctx(),
                PanelInputs {
                    settings: &mut s.settings,
                    stats: &s.stats,
                    profile: &mut s.profile,
                    current: "builtin:straight",
                    scenes: &[],
                    toggles: &mut s.toggles,
                    scene: &mut s.scene.file,
                    camera: &mut s.camera,
                    facts: &[],
                    extent: 20.0,
                },
            );
        },
        state,
    );
    h.run();
    h.run();
    let screen = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1280.0, 720.0));
    // The plot's peak label sits on it; each pass's line has its legend below it.
    for (i, pass) in passes.iter().enumerate() {
        let label = format!("{pass}: {:.2} ms", (i + 1) as f64 * (1.0 + 119.0 / 120.0));
        let rect = h.get_by_label(&label).rect();
        assert!(screen.contains_rect(rect), "{label} lies at {rect:?}, outside the 1280x720 window");
    }
    let frame = h.get_by_label("frame: 0.00 ms GPU").rect();
    assert!(screen.contains_rect(frame));
}

#[test]
fn camera_and_light_edits_move_the_orbit_and_the_shaded_light_as_the_loader_would() {
    let mut scene = EditableScene::load(PAIR).unwrap();
    let loaded = scene.loaded().unwrap();
    let mut settings = loaded.scene.as_ref().unwrap().settings.clone().validate().unwrap();
    let content = loaded.prepare();
    let mut orbit = scene_view::orbit_for(&content, &settings, None, 1.6);
    let camera_edit = SceneEdits { camera: true, ..Default::default() };
    let before = scene_view::camera_view(&orbit, &content, &settings);
    // A new eye: the orbit turns and zooms to put it there, about the same look-at point.
    let mut now = before;
    now.position = [before.look_at[0] + 30.0, before.look_at[1] + 12.0, before.look_at[2] - 40.0];
    scene_view::apply_camera(&mut orbit, &mut settings, &content, &before, &now, &camera_edit);
    let after = scene_view::camera_view(&orbit, &content, &settings);
    for i in 0..3 {
        assert!((after.position[i] - now.position[i]).abs() < 1e-3, "{:?} against {:?}", after.position, now.position);
        assert!((after.look_at[i] - before.look_at[i]).abs() < 1e-4);
    }
    assert_eq!((settings.camera_yaw, settings.camera_pitch), (orbit.yaw, orbit.pitch));
    // A new look-at point: the target moves there.
    let before = after;
    let mut now = before;
    now.look_at[0] += 3.0;
    scene_view::apply_camera(&mut orbit, &mut settings, &content, &before, &now, &camera_edit);
    let after = scene_view::camera_view(&orbit, &content, &settings);
    assert!((after.look_at[0] - now.look_at[0]).abs() < 1e-4);

    // The point light moved: the shaded direction is the one the scene loader gives it.
    if let vkhr::scene::Light::Point { position, .. } = &mut scene.file.lights[0] {
        *position = [-20.0, 90.0, 35.0];
    }
    scene_view::apply_light(&scene, &content, &mut settings);
    let loader = scene.loaded().unwrap().scene.unwrap().settings.light_direction;
    for i in 0..3 {
        assert!((settings.light_direction[i] - loader[i]).abs() < 1e-3, "{:?} against {loader:?}", settings.light_direction);
    }
}
