//! What the program draws and with which settings, from an INPUT and the command line: shared by
//! the headless program (`app`) and the viewer (a dropped file, a scene picked in the panel).

use crate::cli::Cli;
use crate::hair::{self, HairStyle, LoadError, LoadReport};
use crate::mesh::Mesh;
use crate::render::{PreparedStyle, SceneContent};
use crate::scene::SceneStyle;
use crate::settings::{RenderSettings, SettingError, SettingsDraft};

/// The settings the command line asks for: defaults, then `--renderer`, then each `--set`.
pub fn settings_from(cli: &Cli) -> Result<RenderSettings, SettingError> {
    settings_over(SettingsDraft::default(), cli)
}

/// `base` (e.g. a scene's settings), then `--renderer`, then each `--set`. Each value is
/// checked against its own bounds as it is set; the rules between settings (`lod_near <
/// lod_far`) once on the result, so the order of the `--set`s does not matter.
pub fn settings_over(base: SettingsDraft, cli: &Cli) -> Result<RenderSettings, SettingError> {
    let mut draft = base;
    if let Some(kind) = cli.renderer {
        draft.renderer = kind;
    }
    for assignment in &cli.set {
        draft.apply(assignment)?;
    }
    draft.validate()
}

/// What one INPUT brings: hair styles (one for a hair file), meshes, and for a `.ron` scene
/// its settings and camera distance.
#[derive(Clone, Debug)]
pub struct LoadedInput {
    pub styles: Vec<SceneStyle>,
    pub meshes: Vec<Mesh>,
    pub report: LoadReport,
    /// Some for a scene file.
    pub scene: Option<SceneExtras>,
}

impl LoadedInput {
    /// Every style's strands as one style (for `--export`).
    pub fn merged_style(&self, input: &str) -> HairStyle {
        crate::scene::merge(std::path::Path::new(input), self.styles.iter().map(|s| s.style.clone()).collect())
    }

    /// What the renderer draws: each style prepared, with its material's width and exponent.
    pub fn prepare(&self) -> SceneContent {
        let styles = self
            .styles
            .iter()
            .map(|s| {
                let mut hints = s.style.shading.clone();
                hints.specular_exponent = s.exponent.or(hints.specular_exponent);
                PreparedStyle { hair: hair::prepare::prepare(&s.style), hints, width: s.width }
            })
            .collect();
        SceneContent { styles, meshes: self.meshes.clone() }
    }

    pub fn strands(&self) -> usize {
        self.styles.iter().map(|s| s.style.strands()).sum()
    }
}

/// A scene's settings (each within its bounds) and camera distance (in radii).
#[derive(Clone, Debug)]
pub struct SceneExtras {
    pub settings: SettingsDraft,
    pub camera_distance: Option<f32>,
}

/// Is `input` a scene file (`.ron`)?
pub fn is_scene(input: &str) -> bool {
    input.to_ascii_lowercase().ends_with(".ron")
}

/// Load an INPUT as the command line does (and the viewer, for a dropped file): a `.ron`
/// scene through `scene::load`, anything else (`.hair`, `.tfx`, `.tfxproj`, `builtin:`)
/// through `hair::load`. The error is one line, `path: problem`.
pub fn load_input(input: &str) -> Result<LoadedInput, LoadError> {
    if is_scene(input) {
        let scene = crate::scene::load(std::path::Path::new(input))?;
        let extras = SceneExtras { settings: scene.settings, camera_distance: scene.camera_distance };
        Ok(LoadedInput { styles: scene.styles, meshes: scene.meshes, report: scene.report, scene: Some(extras) })
    } else {
        let (style, report) = hair::load(input)?;
        let styles = vec![SceneStyle { style, width: None, exponent: None }];
        Ok(LoadedInput { styles, meshes: Vec::new(), report, scene: None })
    }
}
