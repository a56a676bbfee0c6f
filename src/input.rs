//! What the program draws and with which settings, from an INPUT and the command line: shared by
//! the headless program (`app`) and the viewer (a dropped file, a scene picked in the panel).
//!
//! * `load_input`: a `.ron` scene through `scene::load`, anything else through `hair::load`,
//!   each style and mesh checked for drawing (coordinates, size, zero-length segments).
//! * `settings_over`: a scene's settings, then `--renderer` and every `--set`, each checked
//!   against its own bounds as it comes, and the whole checked once at the end.
//! * `LoadedInput::prepare`: the renderer's content, relative to the content's centre.

use crate::cli::Cli;
use crate::hair::{self, HairStyle, LoadError, LoadReport};
use crate::render::{PreparedStyle, SceneContent};
use crate::scene::{SceneMesh, SceneStyle};
use crate::settings::{RenderSettings, SettingError, SettingsDraft};
use glam::DVec3;
use std::path::Path;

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
    pub meshes: Vec<SceneMesh>,
    pub report: LoadReport,
    /// Some for a scene file.
    pub scene: Option<SceneExtras>,
}

/// A scene's settings (each within its bounds) and camera distance (in radii).
#[derive(Clone, Debug)]
pub struct SceneExtras {
    pub settings: SettingsDraft,
    pub camera_distance: Option<f32>,
    /// The camera's look-at point (absolute).
    pub look_at: Option<DVec3>,
}

impl LoadedInput {
    /// Every style's strands as one style, at absolute positions (for `--export`).
    pub fn merged_style(&self, input: &str) -> HairStyle {
        crate::scene::merge(Path::new(input), self.styles.iter().map(SceneStyle::absolute).collect())
    }

    /// The centre of the bounds of every style and mesh, in absolute `f64` coordinates.
    pub fn centre(&self) -> DVec3 {
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        let styles = self.styles.iter().map(|s| (&s.style.points, s.origin));
        let meshes = self.meshes.iter().map(|m| (&m.mesh.positions, m.origin));
        for (points, origin) in styles.chain(meshes) {
            for p in points {
                let p = p.as_dvec3() + origin;
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        if lo.x <= hi.x {
            (lo + hi) * 0.5
        } else {
            DVec3::ZERO
        }
    }

    /// What the renderer draws: each style prepared, with its material's width and exponent,
    /// and every style and mesh moved (in `f64`, then rounded to `f32`) so that the content's
    /// centre is at the origin: precision and volume sizes do not depend on where the hair is.
    pub fn prepare(&self) -> SceneContent {
        let centre = self.centre();
        let styles = self
            .styles
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let mut hints = s.style.shading.clone();
                hints.specular_exponent = s.exponent.or(hints.specular_exponent);
                let hair = hair::prepare::prepare_for_drawing(&s.style, STRAND_ORDER_SEED + i as u64, s.strand_ratio, s.origin - centre);
                PreparedStyle { hair, hints, width: s.width }
            })
            .collect();
        let meshes = self.meshes.iter().map(|m| m.mesh.shifted(m.origin - centre)).collect();
        let look_at = self.scene.as_ref().and_then(|s| s.look_at).map(|t| (t - centre).as_vec3());
        SceneContent { styles, meshes, origin: centre, look_at }
    }

    pub fn strands(&self) -> usize {
        self.styles.iter().map(|s| s.style.strands()).sum()
    }
}

/// Seed of the load-time strand shuffle (style i uses this + i): fixed, so the same file always
/// gives the same strand order.
pub const STRAND_ORDER_SEED: u64 = 0x5742_414e_445f_4f52;

/// Is `input` a scene file (`.ron`)?
pub fn is_scene(input: &str) -> bool {
    input.to_ascii_lowercase().ends_with(".ron")
}

/// Load an INPUT as the command line does (and the viewer, for a dropped file): a `.ron`
/// scene through `scene::load`, anything else (`.hair`, `.tfx`, `.tfxproj`, `builtin:`)
/// through `hair::load`, then checked for drawing (`hair::check_placed`). The error is one
/// line, `path: problem`.
pub fn load_input(input: &str) -> Result<LoadedInput, LoadError> {
    crate::scene_edit::EditableScene::load(input)?.loaded()
}

/// What a load did that the user should see, on stderr: dropped strands and warnings (the
/// notes go to the log).
pub fn report_to_stderr(input: &str, report: &LoadReport) {
    for note in &report.notes {
        log::info!("{input}: {note}");
    }
    if report.dropped_strands > 0 {
        eprintln!("vkhr: {input}: dropped {} strands with non-finite points", report.dropped_strands);
    }
    for warning in &report.warnings {
        eprintln!("vkhr: warning: {input}: {warning}");
    }
}
