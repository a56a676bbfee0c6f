//! RON scenes: camera, lights, hair styles with transforms and materials, and render
//! settings under the same names as `--set`. Paths resolve relative to the scene file.
//!
//! ```ron
//! (
//!     hair: [
//!         (path: "builtin:straight", translate: (0.0, 0.0, 0.0), rotate_y: 0.0, scale: 1.0,
//!          material: (color: Some((0.36, 0.22, 0.12)), alpha: None, width: None, exponent: None)),
//!     ],
//!     camera: (yaw: Some(150.0), pitch: None, fov: None, distance: None),
//!     lights: [Directional(direction: (1.0, 2.0, 1.0), intensity: (0.43, 0.38, 0.28))],
//!     settings: (k_buffer: 16, shadows: adsm),
//! )
//! ```
//!
//! Every hair entry is a style of its own: its own level of detail, volume, width and
//! exponent. `meshes` lists opaque `.obj` meshes (a head under the hair), Lambert shaded:
//!
//! ```ron
//! meshes: [(path: "../meshes/head.obj", color: Some((0.62, 0.52, 0.46)))],
//! ```

use crate::hair::{self, HairStyle, LoadError, LoadReport};
use crate::mesh::Mesh;
use crate::settings::SettingsDraft;
use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraDesc {
    /// Degrees about +Y (`camera_yaw`).
    pub yaw: Option<f32>,
    /// Degrees of elevation (`camera_pitch`).
    pub pitch: Option<f32>,
    /// Vertical field of view in degrees (`fov`).
    pub fov: Option<f32>,
    /// Distance in bounding radii (`--camera-distance`).
    pub distance: Option<f32>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Light {
    /// `direction` points towards the light.
    Directional { direction: [f32; 3], intensity: [f32; 3] },
    /// Shaded as a directional light from the hair's centre towards `position`.
    Point { position: [f32; 3], intensity: [f32; 3] },
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Material {
    /// sRGB colour of every strand of this entry.
    pub color: Option<[f32; 3]>,
    /// Opacity factor of this entry's strands (times `hair_alpha`).
    pub alpha: Option<f32>,
    /// Strand width in pixels of this entry (instead of `strand_width`).
    pub width: Option<f32>,
    /// Kajiya-Kay exponent of this entry (instead of the file's; an explicit
    /// `specular_exponent` setting still wins).
    pub exponent: Option<f32>,
}

fn one() -> f32 {
    1.0
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HairEntry {
    /// `.hair`, `.tfx`, `.tfxproj` (relative to the scene file) or `builtin:NAME`.
    pub path: String,
    #[serde(default)]
    pub translate: [f32; 3],
    /// Degrees about +Y, applied after `scale` and before `translate`.
    #[serde(default)]
    pub rotate_y: f32,
    #[serde(default = "one")]
    pub scale: f32,
    #[serde(default)]
    pub material: Material,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    pub hair: Vec<HairEntry>,
    #[serde(default)]
    pub camera: CameraDesc,
    #[serde(default)]
    pub lights: Vec<Light>,
    /// Checked field by field when the scene loads; the rules between settings are checked
    /// once the command line's `--renderer`/`--set` are applied too.
    #[serde(default)]
    pub settings: SettingsDraft,
    /// Opaque `.obj` meshes.
    #[serde(default)]
    pub meshes: Vec<MeshEntry>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshEntry {
    /// `.obj`, relative to the scene file.
    pub path: String,
    #[serde(default)]
    pub translate: [f32; 3],
    /// Degrees about +Y, applied after `scale` and before `translate`.
    #[serde(default)]
    pub rotate_y: f32,
    #[serde(default = "one")]
    pub scale: f32,
    /// sRGB albedo (default `mesh::DEFAULT_ALBEDO_SRGB`).
    #[serde(default)]
    pub color: Option<[f32; 3]>,
}

/// One placed hair entry of a scene, with the material terms that stay per style.
#[derive(Clone, Debug)]
pub struct SceneStyle {
    /// Transformed, with the material's colour and alpha applied.
    pub style: HairStyle,
    pub width: Option<f32>,
    pub exponent: Option<f32>,
}

/// A loaded scene: its hair styles and meshes, the settings it asks for, and the camera distance.
#[derive(Clone, Debug)]
pub struct Scene {
    pub styles: Vec<SceneStyle>,
    pub meshes: Vec<Mesh>,
    pub report: LoadReport,
    /// Each field within its bounds (the rules between settings come later, with the command line).
    pub settings: SettingsDraft,
    pub camera_distance: Option<f32>,
}

impl Scene {
    /// Every style's strands in one style (`--export`).
    pub fn merged(&self, name: &Path) -> HairStyle {
        merge(name, self.styles.iter().map(|s| s.style.clone()).collect())
    }
}

fn resolve(scene_dir: &Path, path: &str) -> String {
    if path.starts_with("builtin:") || Path::new(path).is_absolute() {
        path.to_string()
    } else {
        scene_dir.join(path).display().to_string()
    }
}

/// Parse scene text (`path` names the file in errors; relative hair paths start from its folder).
pub fn parse(path: &Path, text: &str) -> Result<SceneFile, LoadError> {
    let file: SceneFile = ron::from_str(text).map_err(|e| {
        let p = e.span.start;
        LoadError::new(path, format!("line {}, column {}: {}", p.line, p.col, e.code))
    })?;
    if file.hair.is_empty() {
        return Err(LoadError::new(path, "the scene lists no hair"));
    }
    for mesh in &file.meshes {
        if !(mesh.scale.is_finite() && mesh.scale > 0.0) {
            return Err(LoadError::new(path, format!("{}: scale must be a positive number", mesh.path)));
        }
        if let Some(c) = mesh.color {
            if !c.iter().all(|v| (0.0..=1.0).contains(v)) {
                return Err(LoadError::new(path, format!("{}: color components must lie in [0, 1]", mesh.path)));
            }
        }
    }
    for entry in &file.hair {
        if !(entry.scale.is_finite() && entry.scale > 0.0) {
            return Err(LoadError::new(path, format!("{}: scale must be a positive number", entry.path)));
        }
        if let Some(a) = entry.material.alpha {
            if !(0.0..=1.0).contains(&a) {
                return Err(LoadError::new(path, format!("{}: material alpha must lie in [0, 1]", entry.path)));
            }
        }
    }
    if let Some(d) = file.camera.distance {
        crate::settings::check_camera_distance(d).map_err(|problem| LoadError::new(path, format!("camera.distance: {problem}")))?;
    }
    file.settings.check_fields().map_err(|e| LoadError::new(path, e.to_string()))?;
    Ok(file)
}

/// Load a scene file and everything it references.
pub fn load(path: &Path) -> Result<Scene, LoadError> {
    let bytes = hair::read_file(path)?;
    let text = String::from_utf8(bytes).map_err(|_| LoadError::new(path, "not UTF-8 text"))?;
    let file = parse(path, &text)?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));

    let mut settings = file.settings.clone();
    let mut styles = Vec::new();
    let mut report = LoadReport::default();
    for entry in &file.hair {
        let input = resolve(&dir, &entry.path);
        // Name the scene too: the user opened the scene, not the file it points at.
        let (mut style, r) = hair::load(&input).map_err(|e| LoadError::new(path, e.to_string()))?;
        report.dropped_strands += r.dropped_strands;
        report.notes.extend(r.notes);
        place(&mut style, entry);
        for (what, value, range) in [("width", entry.material.width, 0.1..=64.0), ("exponent", entry.material.exponent, 1.0..=10_000.0)] {
            if let Some(v) = value {
                if !range.contains(&v) {
                    return Err(LoadError::new(path, format!("{}: material {what} must lie in [{}, {}]", entry.path, range.start(), range.end())));
                }
            }
        }
        styles.push(SceneStyle { style, width: entry.material.width, exponent: entry.material.exponent });
    }
    let mut meshes = Vec::new();
    for entry in &file.meshes {
        let mesh_path = PathBuf::from(resolve(&dir, &entry.path));
        let mut mesh = crate::mesh::load(&mesh_path).map_err(|e| LoadError::new(path, e.to_string()))?;
        mesh.place(Vec3::from(entry.translate), entry.rotate_y, entry.scale);
        let srgb = entry.color.unwrap_or(crate::mesh::DEFAULT_ALBEDO_SRGB);
        mesh.albedo = Vec3::from(srgb).map(crate::render::uniforms::srgb_to_linear);
        meshes.push(mesh);
    }
    // The camera and the lights set settings too: each checked under the name the scene gives it.
    let check = |settings: &SettingsDraft, key: &str, what: &str| {
        settings.check_field(key).map_err(|e| LoadError::new(path, format!("{what}: {}", e.problem)))
    };
    if let Some(y) = file.camera.yaw {
        settings.camera_yaw = y;
        check(&settings, "camera_yaw", "camera.yaw")?;
    }
    if let Some(p) = file.camera.pitch {
        settings.camera_pitch = p;
        check(&settings, "camera_pitch", "camera.pitch")?;
    }
    if let Some(f) = file.camera.fov {
        settings.fov = f;
        check(&settings, "fov", "camera.fov")?;
    }
    if let Some(light) = file.lights.first() {
        let (direction, intensity, what) = match light {
            Light::Directional { direction, intensity } => (*direction, *intensity, "direction"),
            Light::Point { position, intensity } => {
                let centre = bounds_centre(styles.iter().flat_map(|s| &s.style.points));
                ((Vec3::from(*position) - centre).to_array(), *intensity, "position")
            }
        };
        settings.light_direction = direction;
        check(&settings, "light_direction", &format!("lights[0].{what}"))?;
        settings.light_intensity = intensity;
        check(&settings, "light_intensity", "lights[0].intensity")?;
        if file.lights.len() > 1 {
            report.notes.push(format!("{} lights: only the first is shaded", file.lights.len()));
        }
    }
    Ok(Scene { styles, meshes, report, settings, camera_distance: file.camera.distance })
}

fn bounds_centre<'a>(points: impl Iterator<Item = &'a Vec3>) -> Vec3 {
    let (lo, hi) = points.fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
    (lo + hi) * 0.5
}

/// Scale, rotate about +Y, translate; the material's colour and alpha become per-point arrays.
fn place(style: &mut HairStyle, entry: &HairEntry) {
    let rotation = Quat::from_rotation_y(entry.rotate_y.to_radians());
    let offset = Vec3::from(entry.translate);
    for p in &mut style.points {
        *p = rotation * (*p * entry.scale) + offset;
    }
    if let Some(t) = &mut style.thickness {
        t.iter_mut().for_each(|x| *x *= entry.scale);
    }
    style.default_thickness *= entry.scale;
    if let Some(c) = entry.material.color {
        style.colors = Some(vec![Vec3::from(c); style.points.len()]);
        style.default_color = Vec3::from(c);
    }
    if let Some(a) = entry.material.alpha {
        let base = style.transparency.take().unwrap_or_else(|| vec![style.default_transparency; style.points.len()]);
        style.transparency = Some(base.into_iter().map(|t| 1.0 - (1.0 - t) * a).collect());
    }
}

/// One style holding every entry's strands (per-point arrays filled in from the defaults of
/// the entries that have none).
pub fn merge(path: &Path, mut styles: Vec<HairStyle>) -> HairStyle {
    if styles.len() == 1 {
        return styles.pop().unwrap();
    }
    let any_thickness = styles.iter().any(|s| s.thickness.is_some());
    let any_transparency = styles.iter().any(|s| s.transparency.is_some());
    let any_colors = styles.iter().any(|s| s.colors.is_some());
    let first = styles[0].clone();
    let mut merged = HairStyle {
        name: path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
        strand_segments: Vec::new(),
        points: Vec::new(),
        thickness: any_thickness.then(Vec::new),
        transparency: any_transparency.then(Vec::new),
        colors: any_colors.then(Vec::new),
        info: String::new(),
        ..first
    };
    for s in styles {
        let n = s.points.len();
        if let Some(t) = &mut merged.thickness {
            // Defaults carry the tip fade that preparation would have given them.
            t.extend(s.thickness.clone().unwrap_or_else(|| {
                let mut faded = vec![s.default_thickness; n];
                for end in s.strand_offsets().iter().skip(1) {
                    faded[end - 1] = 0.0;
                }
                faded
            }));
        }
        if let Some(t) = &mut merged.transparency {
            t.extend(s.transparency.unwrap_or_else(|| vec![s.default_transparency; n]));
        }
        if let Some(c) = &mut merged.colors {
            c.extend(s.colors.unwrap_or_else(|| vec![s.default_color; n]));
        }
        merged.strand_segments.extend(s.strand_segments);
        merged.points.extend(s.points);
    }
    merged
}
