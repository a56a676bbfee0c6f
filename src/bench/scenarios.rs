//! What `vkhr bench` measures: presets of scenes and scenario families. A scenario is one
//! renderer and setting at one camera distance; a family is a sweep of one knob.
//!
//! - `distance`: raster, raymarch and hybrid across distances (the reference program's
//!   64-step distance sweep in the `paper` preset);
//! - `strands`: the strand-ratio sweep (raster and raymarch), as the reference program's;
//! - `steps`: the raymarch-steps sweep, as the reference program's;
//! - `k_buffer`, `volume_resolution`, `antialiasing`, `width` (strand width and width mode),
//!   `shadows` and `ambient_occlusion` (the lighting models), `occlusion_culling` and `lod`
//!   (the hybrid's);
//! - `strand_lod`: the strand level of detail off and on (layer budgets 8, 16, 32; in the
//!   `lod` preset also through the line pipeline instead of the compute rasterizer);
//! - `shadow_term`: each shadow model's visibility alone (`shading=shadows`) against the
//!   reference's transmittance rays;
//!
//! on the TressFX ponytail and bear and the built-in styles.

use crate::settings::RenderSettings;
use anyhow::{bail, Result};

/// One hair input of a preset.
#[derive(Clone, Debug)]
pub struct SceneSpec {
    /// Short name (charts, files).
    pub name: String,
    /// What `input::load_input` takes.
    pub input: String,
}

#[derive(Clone, Debug)]
pub struct Scenario {
    /// The sweep it belongs to (`distance`, `strands`, `steps`, `k_buffer`, …).
    pub family: &'static str,
    /// Index into the preset's scenes.
    pub scene: usize,
    pub settings: RenderSettings,
    /// Camera distance in bounding-sphere radii.
    pub distance: f32,
    /// The swept setting's value as text (`16`, `on`, `world x4`).
    pub value: String,
    /// The same as a number, for the time-against charts.
    pub x: f64,
    /// Compared with the reference renderer (FLIP).
    pub accuracy: bool,
}

impl Scenario {
    pub fn renderer(&self) -> String {
        crate::settings::SettingValue::show_setting(&self.settings.renderer)
    }

    /// `family=value` with the renderer.
    pub fn description(&self) -> String {
        format!("{} {}={}", self.renderer(), self.family, self.value)
    }
}

#[derive(Clone, Debug)]
pub struct Preset {
    pub name: &'static str,
    pub width: u32,
    pub height: u32,
    /// Frames rendered before the measured ones (shader compilation, pool growth).
    pub warmup: usize,
    /// Frames whose per-pass times are taken (medians).
    pub frames: usize,
    /// Measure the scenarios of one scene, family and distance in turn, frame by frame
    /// (`measure::measure_interleaved`), so that their ratios hold on a machine whose speed
    /// drifts; otherwise one after the other.
    pub interleave: bool,
    /// Reference samples per pixel.
    pub samples: u32,
    /// Distances (radii) at which every accuracy family is measured.
    pub accuracy_distances: Vec<f32>,
    pub scenes: Vec<SceneSpec>,
    pub scenarios: Vec<Scenario>,
}

/// Distances of the `shadows` preset: close, the hybrid's blend, and its far end.
const SHADOW_DISTANCES: [f32; 3] = [2.0, 4.0, 8.0];

impl Preset {
    /// Drops every scene not named in `names` (and its scenarios); scene indices are remapped.
    pub fn keep_scenes(&mut self, names: &[String]) -> Result<()> {
        if let Some(unknown) = names.iter().find(|n| !self.scenes.iter().any(|s| &s.name == *n)) {
            let known: Vec<&str> = self.scenes.iter().map(|s| s.name.as_str()).collect();
            bail!("preset {} has no scene {unknown:?} (scenes: {})", self.name, known.join(", "));
        }
        let kept: Vec<usize> = (0..self.scenes.len()).filter(|&i| names.contains(&self.scenes[i].name)).collect();
        self.scenarios.retain(|s| kept.contains(&s.scene));
        for s in &mut self.scenarios {
            s.scene = kept.iter().position(|&k| k == s.scene).unwrap_or(0);
        }
        self.scenes = kept.iter().map(|&k| self.scenes[k].clone()).collect();
        Ok(())
    }
}

pub const PRESETS: &[&str] = &["quick", "distances", "shadows", "lod", "rays", "standard", "paper"];

/// Distances of the `lod` preset (bounding radii): near, the default view's (4.0 at 45°), far.
const LOD_DISTANCES: [f32; 3] = [2.0, 4.0, 8.0];
/// The raymarcher's rays: near, where a voxel covers several pixels, out to where it covers one.
const RAYS_DISTANCES: [f32; 4] = [1.5, 2.0, 4.0, 8.0];

/// Settings `base` with `assignments` applied (all valid by construction).
fn with(base: &RenderSettings, assignments: &[String]) -> Result<RenderSettings> {
    let mut s = base.clone();
    for a in assignments {
        s.apply(a)?;
    }
    Ok(s)
}

fn tressfx(assets: &std::path::Path, name: &str, file: &str) -> Option<SceneSpec> {
    let path = assets.join(file);
    path.exists().then(|| SceneSpec { name: name.into(), input: path.display().to_string() })
}

/// The shared TressFX assets (../shared/assets/tressfx of the source tree, or
/// `VKHR_ASSETS`).
pub fn assets_dir() -> std::path::PathBuf {
    std::env::var_os("VKHR_ASSETS")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/assets/tressfx"))
}

/// The camera distances (radii) of the accuracy study.
const STANDARD_DISTANCES: [f32; 6] = [1.5, 2.0, 4.0, 8.0, 16.0, 32.0];

/// The accuracy study's styles: the ponytail and the bear (when the assets are there) and
/// `builtin:straight`.
fn study_scenes(assets: &std::path::Path) -> Vec<SceneSpec> {
    let mut scenes = Vec::new();
    scenes.extend(tressfx(assets, "ponytail", "ponytail/ponytail.tfxproj"));
    scenes.extend(tressfx(assets, "bear", "bear/bear.tfxproj"));
    scenes.push(SceneSpec { name: "straight".into(), input: "builtin:straight".into() });
    scenes
}

struct Builder {
    scenarios: Vec<Scenario>,
    base: RenderSettings,
}

impl Builder {
    #[allow(clippy::too_many_arguments)]
    fn add(&mut self, family: &'static str, scene: usize, assignments: &[String], distance: f32, value: String, x: f64, accuracy: bool) -> Result<()> {
        let settings = with(&self.base, assignments)?;
        self.scenarios.push(Scenario { family, scene, settings, distance, value, x, accuracy });
        Ok(())
    }

    /// Every renderer at each distance.
    fn distances(&mut self, scene: usize, distances: &[f32], accuracy: &[f32]) -> Result<()> {
        for renderer in ["raster", "raymarch", "hybrid"] {
            for &d in distances {
                let acc = accuracy.iter().any(|a| (a - d).abs() < 1e-4);
                self.add("distance", scene, &[format!("renderer={renderer}")], d, format!("{d}"), d as f64, acc)?;
            }
        }
        Ok(())
    }

    /// The strand level of detail off and on (at several layer budgets), raster, at each
    /// distance.
    fn strand_lod(&mut self, scene: usize, distances: &[f32]) -> Result<()> {
        for &d in distances {
            self.add("strand_lod", scene, &["renderer=raster".into(), "strand_lod=off".into()], d, "off".into(), 0.0, true)?;
            for layers in ["8", "16", "32", "64"] {
                let a = ["renderer=raster".into(), "strand_lod=on".into(), format!("lod_layers={layers}")];
                self.add("strand_lod", scene, &a, d, format!("on {layers}"), layers.parse()?, true)?;
            }
        }
        Ok(())
    }

    /// A sweep of `key` over `values` with `renderer`, at `distance`.
    #[allow(clippy::too_many_arguments)]
    fn sweep(&mut self, family: &'static str, scene: usize, renderer: &str, key: &str, values: &[&str], distance: f32, accuracy: bool) -> Result<()> {
        for v in values {
            let x = v.parse::<f64>().unwrap_or(match *v {
                "on" => 1.0,
                _ => 0.0,
            });
            let mut assignments = vec![format!("renderer={renderer}"), format!("{key}={v}")];
            // The strand sweep measures the strands it names: no level of detail on top.
            if family == "strands" {
                assignments.push("strand_lod=off".into());
            }
            self.add(family, scene, &assignments, distance, v.to_string(), x, accuracy)?;
        }
        Ok(())
    }

    /// The accuracy families at one distance.
    fn accuracy_families(&mut self, scene: usize, d: f32) -> Result<()> {
        self.sweep("k_buffer", scene, "raster", "k_buffer", &["1", "4", "16", "64"], d, true)?;
        self.sweep("antialiasing", scene, "raster", "antialiasing", &["off", "on"], d, true)?;
        self.sweep("volume_resolution", scene, "raymarch", "volume_resolution", &["32", "64", "128", "256"], d, true)?;
        self.sweep("steps", scene, "raymarch", "raymarch_steps", &["32", "128", "512"], d, true)?;
        self.sweep("shadows", scene, "raster", "shadows", &["none", "adsm", "volume"], d, true)?;
        self.sweep("ambient_occlusion", scene, "raster", "ambient_occlusion", &["off", "on"], d, true)?;
        self.sweep("occlusion_culling", scene, "raster", "occlusion_culling", &["off", "on"], d, true)?;
        for far in ["4", "8", "16"] {
            self.add("lod", scene, &["renderer=hybrid".into(), "lod_near=1".into(), format!("lod_far={far}")], d, format!("far {far}"), far.parse()?, true)?;
        }
        for (value, assignments) in [
            ("pixels 1", vec!["width_mode=pixels".to_string(), "strand_width=1".into()]),
            ("pixels 2", vec!["width_mode=pixels".into(), "strand_width=2".into()]),
            ("world x1", vec!["width_mode=world".into(), "thickness_scale=1".into()]),
            ("world x4", vec!["width_mode=world".into(), "thickness_scale=4".into()]),
        ] {
            let mut a = vec!["renderer=raster".to_string()];
            a.extend(assignments);
            self.add("width", scene, &a, d, value.into(), 0.0, true)?;
        }
        Ok(())
    }
}

/// The preset named `name`.
pub fn preset(name: &str) -> Result<Preset> {
    let assets = assets_dir();
    if !assets.is_dir() {
        // An installed binary has no source tree beside it: say what is missing, go on without.
        eprintln!(
            "vkhr bench: no TressFX assets at {} (set VKHR_ASSETS to their folder): the scenes that need them are left out",
            assets.display()
        );
    }
    let base = RenderSettings::default();
    let mut b = Builder { scenarios: Vec::new(), base };
    let preset = match name {
        // CI: a small TressFX style at a small size, a few scenarios of each kind.
        "quick" => {
            let scenes = vec![tressfx(&assets, "testhair1", "testhair1/TestHair1.tfx").unwrap_or(SceneSpec { name: "curly".into(), input: "builtin:curly".into() })];
            b.distances(0, &[2.0, 8.0], &[2.0, 8.0])?;
            b.sweep("strands", 0, "raster", "strand_ratio", &["1", "0.5", "0.25"], 4.0, false)?;
            b.sweep("steps", 0, "raymarch", "raymarch_steps", &["32", "128"], 8.0, true)?;
            b.sweep("k_buffer", 0, "raster", "k_buffer", &["1", "16"], 2.0, true)?;
            Preset { name: "quick", width: 160, height: 90, warmup: 1, frames: 2, interleave: true, samples: 16, accuracy_distances: vec![2.0, 8.0], scenes, scenarios: Vec::new() }
        }
        // The README's FLIP table: raster, raymarch and hybrid at defaults at the standard
        // distances on three styles (a subset of `standard`).
        "distances" => {
            let scenes = study_scenes(&assets);
            let distances = STANDARD_DISTANCES;
            for scene in 0..scenes.len() {
                b.distances(scene, &distances, &distances)?;
            }
            Preset { name: "distances", width: 640, height: 360, warmup: 1, frames: 3, interleave: false, samples: 256, accuracy_distances: distances.to_vec(), scenes, scenarios: Vec::new() }
        }
        // The shadow term alone (white × visibility) of each shadow model, against the
        // reference's transmittance: ADSM at its defaults and at a fine map, volume shadows on
        // the strands, and the raymarcher's.
        "shadows" => {
            let scenes = study_scenes(&assets);
            b.base = with(&b.base, &["shading=shadows".into()])?;
            let models: [(&str, &[&str]); 6] = [
                ("raster adsm", &["renderer=raster", "shadows=adsm"]),
                ("raster adsm 4096 k7", &["renderer=raster", "shadows=adsm", "shadow_map_size=4096", "shadow_kernel=7"]),
                ("raster volume", &["renderer=raster", "shadows=volume"]),
                ("raymarch adsm", &["renderer=raymarch", "shadows=adsm"]),
                ("raymarch volume", &["renderer=raymarch", "shadows=volume"]),
                ("hybrid", &["renderer=hybrid"]),
            ];
            for scene in 0..scenes.len() {
                for d in SHADOW_DISTANCES {
                    for (value, assignments) in models {
                        let a: Vec<String> = assignments.iter().map(|s| s.to_string()).collect();
                        b.add("shadow_term", scene, &a, d, value.into(), 0.0, true)?;
                    }
                }
            }
            Preset { name: "shadows", width: 640, height: 360, warmup: 1, frames: 2, interleave: false, samples: 128, accuracy_distances: SHADOW_DISTANCES.to_vec(), scenes, scenarios: Vec::new() }
        }
        // Strand level of detail: with and without, across distances at the viewer's size.
        "lod" => {
            let scenes = study_scenes(&assets);
            for scene in 0..scenes.len() {
                for d in LOD_DISTANCES {
                    for lod in ["off", "on"] {
                        b.add("strand_lod", scene, &["renderer=raster".into(), format!("strand_lod={lod}")], d, lod.into(), 0.0, true)?;
                    }
                    // The same frames through the line pipeline instead of the compute
                    // rasterizer: its speed-up, and that the image stays.
                    for lod in ["off", "on"] {
                        let a = ["renderer=raster".into(), format!("strand_lod={lod}"), "strand_rasterizer=lines".into()];
                        b.add("strand_lod", scene, &a, d, format!("{lod}, lines"), 0.0, true)?;
                    }
                }
            }
            Preset { name: "lod", width: 1280, height: 720, warmup: 1, frames: 5, interleave: true, samples: 128, accuracy_distances: LOD_DISTANCES.to_vec(), scenes, scenarios: Vec::new() }
        }
        // The raymarcher's rays (`raymarch_resolution`): one per pixel against one per 2x2
        // pixels, alternated, at the viewer's size (64 reference samples: near, a reference
        // frame of the straight hair takes minutes on two cores).
        "rays" => {
            let scenes = study_scenes(&assets);
            for scene in 0..scenes.len() {
                for d in RAYS_DISTANCES {
                    for (value, x) in [("full", 1.0), ("coarse", 2.0), ("auto", 0.0)] {
                        let a = ["renderer=raymarch".into(), format!("raymarch_resolution={value}")];
                        b.add("raymarch_resolution", scene, &a, d, value.into(), x, true)?;
                    }
                }
            }
            Preset { name: "rays", width: 1280, height: 720, warmup: 1, frames: 3, interleave: true, samples: 64, accuracy_distances: RAYS_DISTANCES.to_vec(), scenes, scenarios: Vec::new() }
        }
        // The accuracy study: every family at every standard distance, three styles.
        "standard" => {
            let scenes = study_scenes(&assets);
            let distances = STANDARD_DISTANCES;
            for scene in 0..scenes.len() {
                b.distances(scene, &distances, &distances)?;
                b.sweep("strands", scene, "raster", "strand_ratio", &["1", "0.5", "0.25", "0.125"], 4.0, true)?;
                b.sweep("strands", scene, "raymarch", "strand_ratio", &["1", "0.5", "0.25", "0.125"], 4.0, true)?;
                b.strand_lod(scene, &[2.0, 8.0])?;
                for d in [2.0, 8.0] {
                    b.accuracy_families(scene, d)?;
                }
            }
            Preset { name: "standard", width: 640, height: 360, warmup: 1, frames: 3, interleave: false, samples: 256, accuracy_distances: distances.to_vec(), scenes, scenarios: Vec::new() }
        }
        // The reference program's queue (REFERENCE.md §1) at its size: per style a distance sweep
        // of 64 steps, 64 strand ratios, 65 raymarch step counts; its 121 frames become 10
        // warm-up and 60 measured. Its distances (200..1972 units for the ponytail) span about
        // 10x; here 2..20 radii. Accuracy at the standard distances.
        "paper" => {
            let mut scenes = Vec::new();
            scenes.extend(tressfx(&assets, "ponytail", "ponytail/ponytail.tfxproj"));
            scenes.extend(tressfx(&assets, "bear", "bear/bear.tfxproj"));
            if scenes.is_empty() {
                bail!("the paper preset needs the TressFX ponytail and bear (looked in {})", assets.display());
            }
            let sweep: Vec<f32> = (0..64).map(|k| 2.0 + 18.0 * k as f32 / 63.0).collect();
            let standard = STANDARD_DISTANCES;
            for scene in 0..scenes.len() {
                let mut all = sweep.clone();
                all.extend(standard);
                b.distances(scene, &all, &standard)?;
                let ratios: Vec<String> = (0..64).map(|k| format!("{}", (64 - k) as f32 / 64.0)).collect();
                let ratios: Vec<&str> = ratios.iter().map(|s| s.as_str()).collect();
                b.sweep("strands", scene, "raster", "strand_ratio", &ratios, 4.0, false)?;
                b.sweep("strands", scene, "raymarch", "strand_ratio", &ratios, 4.0, false)?;
                let steps: Vec<String> = (0..65).map(|k| (512 - 7 * k).to_string()).collect();
                let steps: Vec<&str> = steps.iter().map(|s| s.as_str()).collect();
                b.sweep("steps", scene, "raymarch", "raymarch_steps", &steps, 8.0, false)?;
            }
            Preset { name: "paper", width: 1280, height: 720, warmup: 10, frames: 60, interleave: false, samples: 256, accuracy_distances: standard.to_vec(), scenes, scenarios: Vec::new() }
        }
        other => bail!("no benchmark preset {other:?} (presets: {})", PRESETS.join(", ")),
    };
    Ok(Preset { scenarios: b.scenarios, ..preset })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_hold_their_families() {
        let quick = preset("quick").unwrap();
        assert!(quick.scenarios.iter().any(|s| s.family == "distance" && s.accuracy));
        assert!(quick.scenarios.iter().all(|s| s.scene < quick.scenes.len()));
        let standard = preset("standard").unwrap();
        for family in ["distance", "strands", "strand_lod", "k_buffer", "volume_resolution", "antialiasing", "width", "shadows", "ambient_occlusion", "occlusion_culling", "lod", "steps"] {
            assert!(standard.scenarios.iter().any(|s| s.family == family), "{family}");
        }
        let rays = preset("rays").unwrap();
        for value in ["full", "coarse", "auto"] {
            assert!(rays.scenarios.iter().any(|s| s.family == "raymarch_resolution" && s.value == value && s.accuracy), "{value}");
        }
        assert!(preset("nonsense").is_err());
    }
}
