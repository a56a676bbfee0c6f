//! A scene as the viewer's scene panel edits it: the scene file's description (transforms,
//! materials, camera, lights) beside the files it references, read once. An edit re-places
//! the sources (`loaded`) without reading them again; `to_ron` writes the scene back, with
//! every path absolute, so that the saved file loads to the same image wherever it is saved.
//!
//! A plain hair file (or `builtin:NAME`) edits as a scene of one entry.

use crate::hair::{self, LoadError};
use crate::input::{LoadedInput, SceneExtras};
use crate::scene::{self, CameraDesc, HairEntry, Light, Material, SceneFile, SceneStyle, Sources};
use crate::settings::RenderSettings;
use glam::DVec3;
use std::path::{Path, PathBuf};

#[derive(Clone, Debug)]
pub struct EditableScene {
    /// The INPUT it came from: a `.ron` scene, a hair file or `builtin:NAME`.
    pub input: String,
    /// What the panel edits. For a hair file: one entry, its path the INPUT.
    pub file: SceneFile,
    sources: Sources,
}

/// A hair entry at the origin with the file's own look.
pub fn plain_entry(path: &str) -> HairEntry {
    HairEntry { path: path.to_string(), translate: [0.0; 3], rotate_y: 0.0, rotate_x: 0.0, rotate_z: 0.0, scale: 1.0, material: Material::default() }
}

impl EditableScene {
    /// Read an INPUT and everything it references (errors as `input::load_input` gives them).
    pub fn load(input: &str) -> Result<EditableScene, LoadError> {
        if crate::input::is_scene(input) {
            let path = Path::new(input);
            let bytes = hair::read_file(path)?;
            let text = String::from_utf8(bytes).map_err(|_| LoadError::new(path, "not UTF-8 text"))?;
            let file = scene::parse(path, &text)?;
            let sources = scene::load_sources(path, &file)?;
            Ok(EditableScene { input: input.to_string(), file, sources })
        } else {
            let loaded = hair::load(input)?;
            let file = SceneFile {
                hair: vec![plain_entry(input)],
                camera: CameraDesc::default(),
                lights: Vec::new(),
                settings: Default::default(),
                meshes: Vec::new(),
            };
            Ok(EditableScene { input: input.to_string(), file, sources: Sources { hair: vec![loaded], meshes: Vec::new() } })
        }
    }

    pub fn is_scene(&self) -> bool {
        crate::input::is_scene(&self.input)
    }

    /// The sources placed as `file` now says, checked for drawing.
    pub fn loaded(&self) -> Result<LoadedInput, LoadError> {
        if !self.is_scene() && self.file.hair.len() == 1 && self.file.hair[0] == plain_entry(&self.input) {
            // An unedited hair file: placed at the origin, named by itself in errors.
            let (style, mut report) = self.sources.hair[0].clone();
            hair::check_placed(&style, DVec3::ZERO, &mut report).map_err(|problem| LoadError::new(&self.input, problem))?;
            return Ok(LoadedInput { styles: vec![SceneStyle::unplaced(style)], meshes: Vec::new(), report, scene: None });
        }
        let path = Path::new(&self.input);
        let placed = scene::assemble(path, &self.file, &self.sources)?;
        let extras = self.is_scene().then(|| SceneExtras {
            settings: placed.settings.clone(),
            camera_distance: placed.camera_distance,
            look_at: placed.look_at,
        });
        Ok(LoadedInput { styles: placed.styles, meshes: placed.meshes, report: placed.report, scene: extras })
    }

    /// Per hair entry, the style as its file loaded it (for the panel's header facts).
    pub fn source_styles(&self) -> impl Iterator<Item = &hair::HairStyle> {
        self.sources.hair.iter().map(|(style, _)| style)
    }

    /// The scene as RON: `file` with every path absolute, `settings` in full (so that no
    /// default of a later version changes the image), the camera given.
    pub fn to_ron(&self, settings: &RenderSettings, camera: CameraDesc) -> String {
        let dir = if self.is_scene() { scene::scene_dir(Path::new(&self.input)) } else { PathBuf::from(".") };
        let mut file = self.file.clone();
        for entry in &mut file.hair {
            entry.path = absolute(&dir, &entry.path);
        }
        for entry in &mut file.meshes {
            entry.path = absolute(&dir, &entry.path);
        }
        file.settings = settings.draft();
        file.camera = camera;
        // The settings hold the light as it is shaded now (rotated with L, edited in the panel):
        // the first light follows them unless it still gives that direction.
        let shaded = Light::Directional { direction: settings.light_direction, intensity: settings.light_intensity };
        let still_shaded = match file.lights.first() {
            Some(Light::Directional { direction, .. }) => *direction == settings.light_direction,
            Some(Light::Point { position, .. }) => {
                let centre = self.loaded().map(|l| LoadedInput { meshes: Vec::new(), ..l }.centre()).unwrap_or(DVec3::ZERO);
                (DVec3::from(*position) - centre).as_vec3().to_array() == settings.light_direction
            }
            None => false,
        };
        match file.lights.first_mut() {
            Some(Light::Point { intensity, .. } | Light::Directional { intensity, .. }) if still_shaded => {
                *intensity = settings.light_intensity;
            }
            Some(first) => *first = shaded,
            None => file.lights.push(shaded),
        }
        let config = ron::ser::PrettyConfig::default().struct_names(false);
        let body = ron::ser::to_string_pretty(&file, config).expect("a scene file always serializes");
        format!("// Saved by vkhr {} from {}.\n{body}\n", env!("CARGO_PKG_VERSION"), self.input)
    }
}

/// `path` as an absolute path (relative ones start from `dir`); `builtin:` names stay.
fn absolute(dir: &Path, path: &str) -> String {
    if path.starts_with("builtin:") {
        return path.to_string();
    }
    let joined = if Path::new(path).is_absolute() { PathBuf::from(path) } else { dir.join(path) };
    std::fs::canonicalize(&joined).unwrap_or(joined).display().to_string()
}

/// `vkhr-scene-YYYYMMDD-HHMMSS-mmm.ron` (UTC) for a time in milliseconds since 1970.
pub fn saved_scene_name(unix_ms: u64) -> String {
    crate::viewer::screenshot_name(unix_ms).replacen("vkhr-", "vkhr-scene-", 1).replace(".png", ".ron")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_saved_scene_parses_back_to_the_edited_description() {
        let mut scene = EditableScene::load("builtin:curly").unwrap();
        scene.file.hair[0].translate = [1.5, -2.0, 0.25];
        scene.file.hair[0].rotate_y = 30.0;
        scene.file.hair[0].rotate_x = -15.0;
        scene.file.hair[0].material.color = Some([0.5, 0.25, 0.125]);
        scene.file.hair[0].material.strand_ratio = Some(0.5);
        let settings = RenderSettings::default();
        let camera = CameraDesc { yaw: Some(20.0), pitch: Some(-5.0), fov: Some(30.0), distance: Some(3.0), look_at: Some([1.0, 2.0, 3.0]) };
        let text = scene.to_ron(&settings, camera.clone());
        let back = scene::parse(Path::new("saved.ron"), &text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(back.hair, scene.file.hair);
        assert_eq!(back.camera, camera);
        assert_eq!(back.settings, settings.draft());
        assert_eq!(
            back.lights,
            vec![Light::Directional { direction: settings.light_direction, intensity: settings.light_intensity }]
        );
    }

    #[test]
    fn saved_scene_names_are_utc_dates() {
        assert_eq!(saved_scene_name(0), "vkhr-scene-19700101-000000-000.ron");
    }
}
