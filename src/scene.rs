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
//!
//! An entry's `translate` is kept in `f64` as the placed style's (or mesh's) origin; scale and
//! rotation apply in `f32` relative to it. A transform that is not finite, or whose result
//! reaches beyond `hair::MAX_COORDINATE` or is smaller than `hair::MIN_EXTENT`, is an error
//! naming the scene, the entry and the problem.

use crate::hair::{self, HairStyle, LoadError, LoadReport};
use crate::mesh::Mesh;
use crate::settings::SettingsDraft;
use glam::{DVec3, Quat, Vec3};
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
    /// The point the camera orbits and looks at, in the scene's coordinates; None: the centre
    /// of everything it frames.
    pub look_at: Option<[f64; 3]>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Light {
    /// `direction` points towards the light.
    Directional { direction: [f32; 3], intensity: [f32; 3] },
    /// Shaded as a directional light from the hair's centre towards `position`.
    Point { position: [f64; 3], intensity: [f32; 3] },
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
    /// Fraction of this entry's strands drawn (times the `strand_ratio` setting).
    pub strand_ratio: Option<f32>,
}

fn one() -> f32 {
    1.0
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HairEntry {
    /// `.hair`, `.tfx`, `.tfxproj` (relative to the scene file) or `builtin:NAME`.
    pub path: String,
    /// Kept in `f64`: the placed style's origin (see `SceneStyle::origin`).
    #[serde(default)]
    pub translate: [f64; 3],
    /// Degrees about +Y, applied after `scale` (and `rotate_z`, `rotate_x`) and before
    /// `translate`.
    #[serde(default)]
    pub rotate_y: f32,
    /// Degrees about +X, applied before `rotate_y`.
    #[serde(default)]
    pub rotate_x: f32,
    /// Degrees about +Z, applied first.
    #[serde(default)]
    pub rotate_z: f32,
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
    pub translate: [f64; 3],
    /// Degrees about +Y, +X and +Z, as a hair entry's.
    #[serde(default)]
    pub rotate_y: f32,
    #[serde(default)]
    pub rotate_x: f32,
    #[serde(default)]
    pub rotate_z: f32,
    #[serde(default = "one")]
    pub scale: f32,
    /// sRGB albedo (default `mesh::DEFAULT_ALBEDO_SRGB`).
    #[serde(default)]
    pub color: Option<[f32; 3]>,
}

/// One placed hair entry of a scene, with the material terms that stay per style.
#[derive(Clone, Debug)]
pub struct SceneStyle {
    /// Scaled and rotated (in `f32`), relative to `origin`; with the material's colour and
    /// alpha applied.
    pub style: HairStyle,
    /// Where the style's points are measured from (the entry's `translate`), in `f64` so that
    /// hair far from the world's origin keeps its shape.
    pub origin: DVec3,
    pub width: Option<f32>,
    pub exponent: Option<f32>,
    /// Fraction of its strands drawn (times `strand_ratio`); None: all.
    pub strand_ratio: Option<f32>,
}

impl SceneStyle {
    /// A style straight from a file, at the world's origin.
    pub fn unplaced(style: HairStyle) -> SceneStyle {
        SceneStyle { style, origin: DVec3::ZERO, width: None, exponent: None, strand_ratio: None }
    }

    /// The style with absolute positions (rounded to `f32`), as `--export` writes it.
    pub fn absolute(&self) -> HairStyle {
        let mut style = self.style.clone();
        if self.origin != DVec3::ZERO {
            for p in &mut style.points {
                *p = (p.as_dvec3() + self.origin).as_vec3();
            }
        }
        style
    }
}

/// One placed mesh of a scene: positions relative to `origin` (`f64`), like `SceneStyle`.
#[derive(Clone, Debug)]
pub struct SceneMesh {
    pub mesh: Mesh,
    pub origin: DVec3,
}

/// A loaded scene: its hair styles and meshes, the settings it asks for, and the camera distance.
#[derive(Clone, Debug)]
pub struct Scene {
    pub styles: Vec<SceneStyle>,
    pub meshes: Vec<SceneMesh>,
    pub report: LoadReport,
    /// Each field within its bounds (the rules between settings come later, with the command line).
    pub settings: SettingsDraft,
    pub camera_distance: Option<f32>,
    /// The point the camera looks at (absolute); None: the centre of what it frames.
    pub look_at: Option<DVec3>,
}

impl Scene {
    /// Every style's strands in one style, at absolute positions (`--export`).
    pub fn merged(&self, name: &Path) -> HairStyle {
        merge(name, self.styles.iter().map(SceneStyle::absolute).collect())
    }
}

fn resolve(scene_dir: &Path, path: &str) -> String {
    if path.starts_with("builtin:") || Path::new(path).is_absolute() {
        path.to_string()
    } else {
        scene_dir.join(path).display().to_string()
    }
}

/// `(x, y, z)` as a scene file writes it (3 significant digits).
fn triple<T: Copy + Into<f64>>(v: &[T; 3]) -> String {
    let [x, y, z] = v.map(|c| hair::short_number(c.into()));
    format!("({x}, {y}, {z})")
}

/// An entry's rotation: about Z, then X, then Y (degrees).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rotation {
    pub y: f32,
    pub x: f32,
    pub z: f32,
}

impl Rotation {
    pub fn quat(self) -> Quat {
        Quat::from_rotation_y(self.y.to_radians()) * Quat::from_rotation_x(self.x.to_radians()) * Quat::from_rotation_z(self.z.to_radians())
    }
}

impl HairEntry {
    pub fn rotation(&self) -> Rotation {
        Rotation { y: self.rotate_y, x: self.rotate_x, z: self.rotate_z }
    }
}

impl MeshEntry {
    pub fn rotation(&self) -> Rotation {
        Rotation { y: self.rotate_y, x: self.rotate_x, z: self.rotate_z }
    }
}

/// An entry's transform, for messages (`rotate_x`/`rotate_z` only when set).
fn transform(translate: &[f64; 3], rotation: Rotation, scale: f32) -> String {
    let mut turn = format!("rotate_y {}", hair::short_number(rotation.y.into()));
    for (name, value) in [("rotate_x", rotation.x), ("rotate_z", rotation.z)] {
        if value != 0.0 {
            turn.push_str(&format!(", {name} {}", hair::short_number(value.into())));
        }
    }
    format!("translate {}, {turn}, scale {}", triple(translate), hair::short_number(scale.into()))
}

/// What is wrong with an entry's transform, if anything: the translation finite and within
/// `hair::MAX_COORDINATE`, the rotations finite, the scale finite and positive.
fn check_transform(translate: &[f64; 3], rotation: Rotation, scale: f32) -> Result<(), String> {
    if !translate.iter().all(|t| t.is_finite() && t.abs() <= hair::MAX_COORDINATE) {
        return Err(format!(
            "translate must be finite and within ±{:e}, got {}",
            hair::MAX_COORDINATE,
            triple(translate)
        ));
    }
    for (name, value) in [("rotate_y", rotation.y), ("rotate_x", rotation.x), ("rotate_z", rotation.z)] {
        if !value.is_finite() {
            return Err(format!("{name} must be a finite number of degrees, got {}", hair::short_number(value.into())));
        }
    }
    if !(scale.is_finite() && scale > 0.0) {
        return Err(format!("scale must be a positive number, got {}", hair::short_number(scale.into())));
    }
    Ok(())
}

/// Parse scene text (`path` names the file in errors; relative hair paths start from its folder).
/// Everything that needs no file is checked here: transforms, materials, the camera and each
/// setting's bounds.
pub fn parse(path: &Path, text: &str) -> Result<SceneFile, LoadError> {
    let file: SceneFile = ron::from_str(text).map_err(|e| {
        let p = e.span.start;
        LoadError::new(path, format!("line {}, column {}: {}", p.line, p.col, e.code))
    })?;
    if file.hair.is_empty() {
        return Err(LoadError::new(path, "the scene lists no hair"));
    }
    for (i, mesh) in file.meshes.iter().enumerate() {
        let fail = |problem: String| LoadError::new(path, format!("meshes[{i}] {}: {problem}", mesh.path));
        check_transform(&mesh.translate, mesh.rotation(), mesh.scale).map_err(fail)?;
        if let Some(c) = mesh.color {
            if !c.iter().all(|v| (0.0..=1.0).contains(v)) {
                return Err(fail(format!("color components must lie between 0 and 1, got {}", triple(&c))));
            }
        }
    }
    for (i, entry) in file.hair.iter().enumerate() {
        let fail = |problem: String| LoadError::new(path, format!("hair[{i}] {}: {problem}", entry.path));
        check_transform(&entry.translate, entry.rotation(), entry.scale).map_err(fail)?;
        let m = &entry.material;
        if let Some(c) = m.color {
            if !c.iter().all(|v| (0.0..=1.0).contains(v)) {
                return Err(fail(format!("material color components must lie between 0 and 1, got {}", triple(&c))));
            }
        }
        for (what, value, range) in [
            ("alpha", m.alpha, 0.0..=1.0),
            ("width", m.width, 0.1..=64.0),
            ("exponent", m.exponent, 1.0..=10_000.0),
        ] {
            if let Some(v) = value {
                if !range.contains(&v) {
                    return Err(fail(format!("material {what} must lie between {} and {}, got {v}", range.start(), range.end())));
                }
            }
        }
    }
    if let Some(r) = file.hair.iter().enumerate().find_map(|(i, e)| e.material.strand_ratio.filter(|r| !(*r > 0.0 && *r <= 1.0)).map(|r| (i, r))) {
        let (i, value) = r;
        return Err(LoadError::new(path, format!("hair[{i}] {}: material strand_ratio must be above 0 and at most 1, got {value}", file.hair[i].path)));
    }
    if let Some(t) = file.camera.look_at {
        if !t.iter().all(|c| c.is_finite() && c.abs() <= hair::MAX_COORDINATE) {
            return Err(LoadError::new(path, format!("camera.look_at must be finite and within ±{:e}, got {}", hair::MAX_COORDINATE, triple(&t))));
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
    let sources = load_sources(path, &file)?;
    assemble(path, &file, &sources)
}

/// The files a scene references, as they load, before its transforms and materials: kept by
/// the viewer so that an edit in the scene panel re-places them without reading them again.
#[derive(Clone, Debug, Default)]
pub struct Sources {
    /// Per hair entry: its style and what loading it reported.
    pub hair: Vec<(HairStyle, LoadReport)>,
    pub meshes: Vec<Mesh>,
}

/// The folder a scene's relative paths start from.
pub fn scene_dir(path: &Path) -> PathBuf {
    path.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."))
}

/// Read every hair file and mesh `file` lists (`path` is the scene, for messages and
/// relative paths).
pub fn load_sources(path: &Path, file: &SceneFile) -> Result<Sources, LoadError> {
    let dir = scene_dir(path);
    let mut sources = Sources::default();
    for entry in &file.hair {
        // Name the scene too: the user opened the scene, not the file it points at.
        let loaded = hair::load(&resolve(&dir, &entry.path)).map_err(|e| LoadError::new(path, e.to_string()))?;
        sources.hair.push(loaded);
    }
    for entry in &file.meshes {
        let mesh_path = PathBuf::from(resolve(&dir, &entry.path));
        sources.meshes.push(crate::mesh::load(&mesh_path).map_err(|e| LoadError::new(path, e.to_string()))?);
    }
    Ok(sources)
}

/// Place `sources` as `file` says (transforms, materials), check each placed style and mesh,
/// and take the camera and first light into the settings.
pub fn assemble(path: &Path, file: &SceneFile, sources: &Sources) -> Result<Scene, LoadError> {
    let mut settings = file.settings.clone();
    let mut styles = Vec::new();
    let mut report = LoadReport::default();
    for (i, (entry, (source, r))) in file.hair.iter().zip(&sources.hair).enumerate() {
        let mut style = source.clone();
        let name = format!("hair[{i}] {}", entry.path);
        report.dropped_strands += r.dropped_strands;
        report.notes.extend(r.notes.iter().map(|n| format!("{name}: {n}")));
        report.warnings.extend(r.warnings.iter().map(|w| format!("{name}: {w}")));
        let drawable_before = style.segments() - hair::zero_length_segments(&style);
        place(&mut style, entry);
        let origin = DVec3::from(entry.translate);
        let fail = |problem: String| {
            LoadError::new(path, format!("{name}: {problem} ({})", transform(&entry.translate, entry.rotation(), entry.scale)))
        };
        if drawable_before > 0 && style.segments() == hair::zero_length_segments(&style) {
            return Err(fail("the scale shrinks every segment to zero length".into()));
        }
        let mut entry_report = LoadReport::default();
        hair::check_placed(&style, origin, &mut entry_report).map_err(fail)?;
        report.zero_length_segments += entry_report.zero_length_segments;
        report.notes.extend(entry_report.notes.into_iter().map(|n| format!("{name}: {n}")));
        report.warnings.extend(entry_report.warnings.into_iter().map(|w| format!("{name}: {w}")));
        let m = &entry.material;
        styles.push(SceneStyle { style, origin, width: m.width, exponent: m.exponent, strand_ratio: m.strand_ratio });
    }
    let mut meshes = Vec::new();
    for (i, (entry, source)) in file.meshes.iter().zip(&sources.meshes).enumerate() {
        let mut mesh = source.clone();
        mesh.place(Vec3::ZERO, entry.rotation().quat(), entry.scale);
        let origin = DVec3::from(entry.translate);
        mesh.check_placed(origin).map_err(|problem| {
            let placed = transform(&entry.translate, entry.rotation(), entry.scale);
            LoadError::new(path, format!("meshes[{i}] {}: {problem} ({placed})", entry.path))
        })?;
        let srgb = entry.color.unwrap_or(crate::mesh::DEFAULT_ALBEDO_SRGB);
        mesh.albedo = Vec3::from(srgb).map(crate::render::uniforms::srgb_to_linear);
        meshes.push(SceneMesh { mesh, origin });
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
                let centre = styles_centre(&styles);
                ((DVec3::from(*position) - centre).as_vec3().to_array(), *intensity, "position")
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
    let look_at = file.camera.look_at.map(DVec3::from);
    Ok(Scene { styles, meshes, report, settings, camera_distance: file.camera.distance, look_at })
}

/// The centre of the bounds of every style's points (absolute, in `f64`).
fn styles_centre(styles: &[SceneStyle]) -> DVec3 {
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for s in styles {
        for p in &s.style.points {
            let p = p.as_dvec3() + s.origin;
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    (lo + hi) * 0.5
}

/// Scale and rotate about +Y (in `f32`; the translation is the style's `origin`); the
/// material's colour and alpha become per-point arrays.
fn place(style: &mut HairStyle, entry: &HairEntry) {
    let rotation = entry.rotation().quat();
    for p in &mut style.points {
        *p = rotation * (*p * entry.scale);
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
