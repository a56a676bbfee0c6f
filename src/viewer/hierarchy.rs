//! The scene panel (egui): the camera, the lights, and per hair style and mesh its transform,
//! look and header facts, edited in place in the scene's description (`SceneFile`). Pure UI,
//! no GPU: the viewer applies what it reports (`SceneEdits`) on the next frame, and tests drive
//! it headless with egui_kittest. Every control is a labelled slider (found by its label).

use crate::scene::{Light, MeshEntry, SceneFile};
use egui::{Slider, SliderClamping, Ui};

/// The camera as the panel shows it: absolute coordinates, distance in bounding radii.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraView {
    pub fov: f32,
    pub position: [f32; 3],
    pub look_at: [f32; 3],
    pub distance: f32,
}

/// What loading a style gave, for its header.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StyleFacts {
    pub strands: usize,
    pub vertices: usize,
    pub segments: usize,
    /// Bytes of its GPU vertex and index buffers.
    pub bytes: usize,
}

/// What changed in one frame of the panel.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SceneEdits {
    /// Position, look-at or distance (the orbit follows).
    pub camera: bool,
    /// Field of view.
    pub fov: bool,
    /// The first light (the settings follow).
    pub light: bool,
    /// A transform or material: the content is placed again and a renderer built for it.
    pub content: bool,
    /// "Save scene" was pressed.
    pub save: bool,
}

/// Draw the scene panel. `extent` sizes the translation sliders (the scene's radius);
/// `facts` has one entry per hair entry.
pub fn scene_panel(ui: &mut Ui, file: &mut SceneFile, camera: &mut CameraView, facts: &[StyleFacts], extent: f32) -> SceneEdits {
    let mut edits = SceneEdits::default();
    let reach = (extent.abs() * 4.0).max(1.0);
    if ui.button("Save scene").on_hover_text("Write the scene as RON (vkhr-scene-DATE.ron in the working directory)").clicked() {
        edits.save = true;
    }
    egui::CollapsingHeader::new("Camera").default_open(true).show(ui, |ui| {
        edits.fov |= slider(ui, &mut camera.fov, 5.0..=170.0, "camera fov");
        edits.camera |= triple(ui, &mut camera.position, reach * 4.0, "camera position");
        edits.camera |= triple(ui, &mut camera.look_at, reach, "camera look_at");
        edits.camera |= slider(ui, &mut camera.distance, 0.5..=50.0, "camera distance");
    });
    egui::CollapsingHeader::new("Light").show(ui, |ui| {
        if let Some(light) = file.lights.first_mut() {
            edits.light |= light_controls(ui, light, reach);
        }
        if file.lights.len() > 1 {
            ui.label(format!("{} more lights (only the first is shaded)", file.lights.len() - 1));
        }
    });
    for (i, entry) in file.hair.iter_mut().enumerate() {
        let name = format!("hair[{i}]");
        egui::CollapsingHeader::new(format!("{name} {}", entry.path)).id_salt(&name).show(ui, |ui| {
            if let Some(f) = facts.get(i) {
                ui.label(format!(
                    "{} strands, {} vertices, {} segments, {:.1} MB",
                    f.strands,
                    f.vertices,
                    f.segments,
                    f.bytes as f64 / 1e6
                ));
            }
            let mut translate = entry.translate.map(|t| t as f32);
            if triple(ui, &mut translate, reach, &format!("{name} translate")) {
                entry.translate = translate.map(f64::from);
                edits.content = true;
            }
            edits.content |= slider(ui, &mut entry.rotate_y, -180.0..=180.0, &format!("{name} rotate_y"));
            edits.content |= slider(ui, &mut entry.rotate_x, -180.0..=180.0, &format!("{name} rotate_x"));
            edits.content |= slider(ui, &mut entry.rotate_z, -180.0..=180.0, &format!("{name} rotate_z"));
            edits.content |= log_slider(ui, &mut entry.scale, 0.01..=100.0, &format!("{name} scale"));
            let m = &mut entry.material;
            edits.content |= optional_colour(ui, &mut m.color, &format!("{name} color"));
            edits.content |= optional(ui, &mut m.alpha, 1.0, 0.0..=1.0, &format!("{name} alpha"));
            edits.content |= optional(ui, &mut m.width, 1.0, 0.1..=64.0, &format!("{name} width"));
            edits.content |= optional(ui, &mut m.exponent, 80.0, 1.0..=10_000.0, &format!("{name} exponent"));
            edits.content |= optional(ui, &mut m.strand_ratio, 1.0, 0.01..=1.0, &format!("{name} strand_ratio"));
        });
    }
    for (i, entry) in file.meshes.iter_mut().enumerate() {
        edits.content |= mesh_controls(ui, i, entry, reach);
    }
    edits
}

fn mesh_controls(ui: &mut Ui, i: usize, entry: &mut MeshEntry, reach: f32) -> bool {
    let name = format!("meshes[{i}]");
    let mut changed = false;
    egui::CollapsingHeader::new(format!("{name} {}", entry.path)).id_salt(&name).show(ui, |ui| {
        let mut translate = entry.translate.map(|t| t as f32);
        if triple(ui, &mut translate, reach, &format!("{name} translate")) {
            entry.translate = translate.map(f64::from);
            changed = true;
        }
        changed |= slider(ui, &mut entry.rotate_y, -180.0..=180.0, &format!("{name} rotate_y"));
        changed |= slider(ui, &mut entry.rotate_x, -180.0..=180.0, &format!("{name} rotate_x"));
        changed |= slider(ui, &mut entry.rotate_z, -180.0..=180.0, &format!("{name} rotate_z"));
        changed |= log_slider(ui, &mut entry.scale, 0.01..=100.0, &format!("{name} scale"));
        changed |= optional_colour(ui, &mut entry.color, &format!("{name} color"));
    });
    changed
}

fn light_controls(ui: &mut Ui, light: &mut Light, reach: f32) -> bool {
    let mut changed = false;
    match light {
        Light::Directional { direction, intensity } => {
            changed |= triple(ui, direction, 10.0, "light direction");
            changed |= triple_in(ui, intensity, 0.0..=10.0, "light intensity");
        }
        Light::Point { position, intensity } => {
            let mut p = position.map(|v| v as f32);
            if triple(ui, &mut p, reach * 4.0, "light position") {
                *position = p.map(f64::from);
                changed = true;
            }
            changed |= triple_in(ui, intensity, 0.0..=10.0, "light intensity");
        }
    }
    changed
}

fn slider(ui: &mut Ui, value: &mut f32, range: std::ops::RangeInclusive<f32>, name: &str) -> bool {
    ui.add(Slider::new(value, range).clamping(SliderClamping::Edits).text(name)).changed()
}

fn log_slider(ui: &mut Ui, value: &mut f32, range: std::ops::RangeInclusive<f32>, name: &str) -> bool {
    ui.add(Slider::new(value, range).logarithmic(true).clamping(SliderClamping::Edits).text(name)).changed()
}

/// Three sliders `NAME x|y|z` within ±reach (a typed value may go beyond: the scene's own
/// checks then apply).
fn triple(ui: &mut Ui, value: &mut [f32; 3], reach: f32, name: &str) -> bool {
    triple_in(ui, value, -reach..=reach, name)
}

fn triple_in(ui: &mut Ui, value: &mut [f32; 3], range: std::ops::RangeInclusive<f32>, name: &str) -> bool {
    let mut changed = false;
    for (v, axis) in value.iter_mut().zip(["x", "y", "z"]) {
        let response = ui.add(Slider::new(v, range.clone()).clamping(SliderClamping::Never).text(format!("{name} {axis}")));
        changed |= response.changed();
    }
    changed
}

/// A checkbox `NAME own` (off: the file's or the setting's value) and, on, a slider from `manual`.
fn optional(ui: &mut Ui, value: &mut Option<f32>, manual: f32, range: std::ops::RangeInclusive<f32>, name: &str) -> bool {
    let mut own = value.is_some();
    let mut changed = ui.checkbox(&mut own, format!("{name} own")).changed();
    if !own {
        *value = None;
        return changed;
    }
    let mut v = value.unwrap_or(manual);
    changed |= slider(ui, &mut v, range, name);
    *value = Some(v);
    changed
}

fn optional_colour(ui: &mut Ui, value: &mut Option<[f32; 3]>, name: &str) -> bool {
    let mut own = value.is_some();
    let mut changed = ui.checkbox(&mut own, format!("{name} own")).changed();
    if !own {
        *value = None;
        return changed;
    }
    let mut c = value.unwrap_or([0.5, 0.35, 0.2]);
    ui.horizontal(|ui| {
        changed |= ui.color_edit_button_rgb(&mut c).changed();
        ui.label(name);
    });
    *value = Some(c);
    changed
}
