//! Hair data with no GPU in it: the `HairStyle` type, readers and writers for the file
//! formats, procedural built-in styles, and the preparation step that derives what the
//! renderer draws (tangents, bounds, tip-faded thickness, line-list indices).

pub mod prepare;
pub mod shuffle;
pub mod lod_order;
pub mod procedural;
pub mod tfx;
pub mod tfxproj;
pub mod yuksel;
mod bytes;
pub(crate) mod rng;

use glam::{DVec3, Vec3};
use std::path::Path;

pub use prepare::PreparedHair;

/// A loader error: always names the input and the problem in one line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{path}: {problem}")]
pub struct LoadError {
    pub path: String,
    pub problem: String,
}

impl LoadError {
    pub fn new(path: impl AsRef<Path>, problem: impl Into<String>) -> Self {
        LoadError { path: path.as_ref().display().to_string(), problem: problem.into() }
    }
}

/// Shading terms a file may carry (TressFX projects do); the renderer uses them as defaults.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ShadingHints {
    pub color: Option<Vec3>,
    pub specular_exponent: Option<f32>,
}

/// A hair style: strands as polylines plus optional per-point attributes.
///
/// Invariants (every reader and generator upholds them, `validate` checks them):
/// `points.len() == sum(strand_segments[i] + 1)`, every optional per-point array has
/// `points.len()` entries, at least one strand, every point finite.
#[derive(Clone, Debug, PartialEq)]
pub struct HairStyle {
    pub name: String,
    /// Segments of each strand; that strand has `segments + 1` points.
    pub strand_segments: Vec<u32>,
    pub points: Vec<Vec3>,
    pub thickness: Option<Vec<f32>>,
    pub transparency: Option<Vec<f32>>,
    pub colors: Option<Vec<Vec3>>,
    pub default_thickness: f32,
    pub default_transparency: f32,
    pub default_color: Vec3,
    /// Free-form text (the `.hair` information field).
    pub info: String,
    pub shading: ShadingHints,
}

/// What a load did besides producing the style (policy decisions the user should see).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoadReport {
    /// Strands dropped because a point was NaN or infinite.
    pub dropped_strands: usize,
    /// One-line remarks (ignored sections, generated follow strands, ...).
    pub notes: Vec<String>,
    /// Segments whose two points coincide: preparation leaves them out (neither the strands
    /// nor the volume draw them).
    pub zero_length_segments: usize,
    /// Remarks the user should see on stderr, e.g. that nothing will be drawn (also in the
    /// stats' `load.notes`).
    pub warnings: Vec<String>,
}

/// Default thickness (world units) when a file gives none; the reference's 0.042.
pub const DEFAULT_THICKNESS: f32 = 0.042;
/// Default hair colour (linear RGB) when a file gives none.
pub const DEFAULT_COLOR: Vec3 = Vec3::new(0.55, 0.38, 0.22);

impl HairStyle {
    /// Opaque white strands of thickness 1 with no per-point arrays (tests, synthetic hair).
    pub fn plain(name: &str, strand_segments: Vec<u32>, points: Vec<Vec3>) -> HairStyle {
        HairStyle {
            name: name.into(),
            strand_segments,
            points,
            thickness: None,
            transparency: None,
            colors: None,
            default_thickness: 1.0,
            default_transparency: 0.0,
            default_color: Vec3::ONE,
            info: String::new(),
            shading: ShadingHints::default(),
        }
    }

    pub fn strands(&self) -> usize {
        self.strand_segments.len()
    }

    pub fn segments(&self) -> usize {
        self.strand_segments.iter().map(|&s| s as usize).sum()
    }

    /// Index of each strand's first point, plus one entry past the end.
    pub fn strand_offsets(&self) -> Vec<usize> {
        let mut offsets = Vec::with_capacity(self.strand_segments.len() + 1);
        let mut at = 0usize;
        offsets.push(0);
        for &s in &self.strand_segments {
            at += s as usize + 1;
            offsets.push(at);
        }
        offsets
    }
}

#[cfg(test)]
mod tests;

/// The largest point count any loader produces. GPU indices are `u32`, and the limit also
/// bounds how much a tiny `.tfxproj` can make us generate (134M points is ~1.6 GB of
/// positions, far beyond any real asset: the paper's bear has 4.8M).
pub const MAX_POINTS: u64 = 1 << 27;

/// The largest coordinate magnitude a placed style or mesh may reach. Beyond it the renderer's
/// `f32` products (squared distances, projections, volume sizes) lose all precision or overflow.
pub const MAX_COORDINATE: f64 = 1e15;

/// The smallest extent (the longest side of its bounds) a style with something to draw may
/// have: near 1e-6 the renderer's smallest bounding radius takes over and the framing is
/// wrong; far below, squared lengths underflow in `f32`.
pub const MIN_EXTENT: f64 = 1e-5;

/// A number for a message, to 3 significant digits: `2.26e31`, `0.001`, `1e-30`.
pub fn short_number(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let rounded: f64 = format!("{x:.2e}").parse().unwrap_or(x);
    if (1e-4..1e6).contains(&rounded.abs()) {
        format!("{rounded}")
    } else {
        format!("{rounded:e}")
    }
}

/// Segments of `style` whose two points are equal (what preparation leaves out).
pub fn zero_length_segments(style: &HairStyle) -> usize {
    let offsets = style.strand_offsets();
    offsets
        .windows(2)
        .map(|w| style.points[w[0]..w[1]].windows(2).filter(|pair| pair[0] == pair[1]).count())
        .sum()
}

/// The largest absolute coordinate of `points` placed at `origin` (infinite or NaN if one is not
/// finite), and the longest side of their bounds, in `f64`.
pub fn magnitude_and_extent<'a>(points: impl IntoIterator<Item = &'a Vec3>, origin: DVec3) -> (f64, f64) {
    let mut largest = 0.0f64;
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for p in points {
        let p = p.as_dvec3();
        if !p.is_finite() {
            return (f64::INFINITY, f64::INFINITY);
        }
        largest = largest.max((p + origin).abs().max_element());
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let extent = if lo.x <= hi.x { (hi - lo).max_element() } else { 0.0 };
    (largest, extent)
}

/// Checks that a style placed at `origin` (its points relative to it) can be drawn, and says
/// what will not be: coordinates must be finite and within `MAX_COORDINATE`; a style with
/// drawable segments must span at least `MIN_EXTENT` (`Err` with the problem). Zero-length
/// segments are counted in `report`; when nothing is left to draw that is a warning.
pub fn check_placed(style: &HairStyle, origin: DVec3, report: &mut LoadReport) -> Result<(), String> {
    let (largest, extent) = magnitude_and_extent(&style.points, origin);
    if !largest.is_finite() {
        return Err("points are not finite (the coordinates overflow)".into());
    }
    if largest > MAX_COORDINATE {
        return Err(format!("points reach {}, beyond the limit of ±{MAX_COORDINATE:e}", short_number(largest)));
    }
    let zero = zero_length_segments(style);
    let segments = style.segments();
    report.zero_length_segments += zero;
    if zero == segments {
        report.warnings.push(if segments == 0 {
            "no strand has a segment: nothing to draw".to_string()
        } else {
            format!("all {segments} segments have zero length: nothing to draw")
        });
        return Ok(());
    }
    if extent < MIN_EXTENT {
        return Err(format!("the hair spans only {} units, less than {MIN_EXTENT:e}: too small to draw", short_number(extent)));
    }
    if zero > 0 {
        report.notes.push(format!("{zero} of {segments} segments have zero length and are not drawn"));
    }
    Ok(())
}

/// The names accepted after `builtin:` (the first is the default style).
pub fn builtin_names() -> &'static [&'static str] {
    procedural::NAMES
}

/// Loads a hair style from `builtin:NAME` or from a `.hair`, `.tfx` or `.tfxproj` file
/// (chosen by extension, case-insensitively).
pub fn load(input: &str) -> Result<(HairStyle, LoadReport), LoadError> {
    if let Some(name) = input.strip_prefix("builtin:") {
        return load_builtin(input, name);
    }
    let path = Path::new(input);
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("hair") => yuksel::read(path, &read_file(path)?),
        Some("tfx") => tfx::read(path, &read_file(path)?),
        Some("tfxproj") => {
            let bytes = read_file(path)?;
            // Project files are ASCII; a stray non-UTF-8 byte should not make the whole
            // project unreadable, so decode lossily and let the line parser judge.
            tfxproj::read(path, &String::from_utf8_lossy(&bytes))
        }
        _ => Err(LoadError::new(
            path,
            "unknown format (expected .hair, .tfx, .tfxproj or builtin:NAME)",
        )),
    }
}

fn load_builtin(input: &str, name: &str) -> Result<(HairStyle, LoadReport), LoadError> {
    let style = procedural::generate(name).ok_or_else(|| {
        LoadError::new(
            input,
            format!(
                "unknown built-in style (valid: {})",
                builtin_names().join(", ")
            ),
        )
    })?;
    let report = LoadReport {
        notes: vec![format!(
            "procedural style: {} strands, {} segments",
            style.strands(),
            style.segments()
        )],
        ..LoadReport::default()
    };
    Ok((style, report))
}

/// Reads a whole file, turning an I/O failure into a `LoadError` with the OS's reason.
pub(crate) fn read_file(path: &Path) -> Result<Vec<u8>, LoadError> {
    std::fs::read(path).map_err(|e| LoadError::new(path, format!("cannot read: {e}")))
}

/// Checks the invariants documented on `HairStyle`.
pub fn validate(style: &HairStyle) -> Result<(), String> {
    if style.strand_segments.is_empty() {
        return Err("no strands".into());
    }
    // u64 so a style with absurd segment counts cannot overflow the check itself.
    let expected: u64 = style.strand_segments.iter().map(|&s| s as u64 + 1).sum();
    if expected != style.points.len() as u64 {
        return Err(format!(
            "segment counts need {} points but there are {}",
            bytes::thousands(expected),
            bytes::thousands(style.points.len() as u64)
        ));
    }
    let n = style.points.len();
    let lengths = [
        ("thickness", style.thickness.as_ref().map(Vec::len)),
        ("transparency", style.transparency.as_ref().map(Vec::len)),
        ("colors", style.colors.as_ref().map(Vec::len)),
    ];
    for (what, len) in lengths {
        if let Some(len) = len.filter(|&len| len != n) {
            return Err(format!(
                "{what} array has {len} entries but there are {n} points"
            ));
        }
    }
    if let Some(i) = style.points.iter().position(|p| !p.is_finite()) {
        return Err(format!("point {i} is not finite"));
    }
    Ok(())
}

/// The last step of every reader: applies the shared policies and checks the invariants.
///
/// * NaN policy: a strand with any non-finite point is dropped (with its attributes) and
///   counted in `dropped_strands`; if nothing is left the load fails with "no finite strands".
/// * Non-finite attribute values and defaults are replaced by the defaults (noted), so the
///   renderer never sees NaN thickness or colour.
/// * The point count must not exceed `MAX_POINTS`.
pub(crate) fn finish(
    path: &Path,
    mut style: HairStyle,
    mut report: LoadReport,
) -> Result<(HairStyle, LoadReport), LoadError> {
    if style.points.len() as u64 > MAX_POINTS {
        return Err(LoadError::new(
            path,
            format!(
                "{} points exceed the limit of {}",
                bytes::thousands(style.points.len() as u64),
                bytes::thousands(MAX_POINTS)
            ),
        ));
    }
    let dropped = drop_non_finite_strands(&mut style);
    if dropped > 0 {
        report.dropped_strands += dropped;
        report.notes.push(format!(
            "dropped {dropped} strands with NaN or infinite points"
        ));
    }
    if style.strand_segments.is_empty() {
        return Err(LoadError::new(path, "no finite strands"));
    }
    let replaced = sanitize_attributes(&mut style);
    if replaced > 0 {
        report.notes.push(format!(
            "replaced {replaced} NaN or infinite attribute values by defaults"
        ));
    }
    validate(&style).map_err(|problem| LoadError::new(path, problem))?;
    Ok((style, report))
}

/// Removes every strand that has a non-finite point; returns how many were removed.
fn drop_non_finite_strands(style: &mut HairStyle) -> usize {
    // Fast path: real files are clean, so avoid rebuilding anything.
    if style.points.iter().all(|p| p.is_finite()) {
        return 0;
    }
    let offsets = style.strand_offsets();
    let keep: Vec<bool> = offsets
        .windows(2)
        .map(|w| style.points[w[0]..w[1]].iter().all(|p| p.is_finite()))
        .collect();
    retain_strands(&mut style.points, &offsets, &keep);
    if let Some(v) = style.thickness.as_mut() {
        retain_strands(v, &offsets, &keep);
    }
    if let Some(v) = style.transparency.as_mut() {
        retain_strands(v, &offsets, &keep);
    }
    if let Some(v) = style.colors.as_mut() {
        retain_strands(v, &offsets, &keep);
    }
    let before = style.strand_segments.len();
    let mut flags = keep.iter();
    style
        .strand_segments
        .retain(|_| *flags.next().unwrap_or(&false));
    before - style.strand_segments.len()
}

/// Compacts a per-point array in place, keeping the points of strands whose `keep` is set.
fn retain_strands<T: Copy>(values: &mut Vec<T>, offsets: &[usize], keep: &[bool]) {
    let mut kept = 0;
    for (strand, range) in offsets.windows(2).enumerate() {
        if keep[strand] {
            values.copy_within(range[0]..range[1], kept);
            kept += range[1] - range[0];
        }
    }
    values.truncate(kept);
}

/// Replaces non-finite defaults and per-point attributes; returns how many values changed.
fn sanitize_attributes(style: &mut HairStyle) -> usize {
    let mut replaced = 0;
    let mut fix_f32 = |v: &mut f32, fallback: f32| {
        if !v.is_finite() {
            *v = fallback;
            replaced += 1;
        }
    };
    fix_f32(&mut style.default_thickness, DEFAULT_THICKNESS);
    fix_f32(&mut style.default_transparency, 0.0);
    let (thickness, transparency) = (style.default_thickness, style.default_transparency);
    for v in style.thickness.iter_mut().flatten() {
        fix_f32(v, thickness);
    }
    for v in style.transparency.iter_mut().flatten() {
        fix_f32(v, transparency);
    }
    if !style.default_color.is_finite() {
        style.default_color = DEFAULT_COLOR;
        replaced += 1;
    }
    let color = style.default_color;
    for c in style.colors.iter_mut().flatten() {
        if !c.is_finite() {
            *c = color;
            replaced += 1;
        }
    }
    replaced
}
