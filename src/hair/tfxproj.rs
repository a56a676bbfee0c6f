//! TressFX 3 project files (`.tfxproj`): plain text naming `.tfx` guide files, how many
//! follow strands to grow around each guide, and a few shading terms.
//!
//! Strand order: the sections in file order; within a section its guides (in `.tfx` order)
//! come first, then the follow strands, grouped by guide (guide 0's followers, then guide
//! 1's, ...). Follow strands are generated from a fixed seed plus the section's index, so a
//! project always loads to the same strands.

use super::bytes::thousands;
use super::rng::Rng;
use super::yuksel::file_stem;
use super::{finish, read_file, tfx, HairStyle, LoadError, LoadReport, ShadingHints};
use super::{DEFAULT_COLOR, DEFAULT_THICKNESS, MAX_POINTS};
use glam::Vec3;
use std::path::{Path, PathBuf};

/// Follow strands of section `i` use seed `FOLLOW_SEED + i`.
pub const FOLLOW_SEED: u64 = 0x7F5A_11E5_0000_0000;
/// At most this many names in the "ignored" note, to keep it one short line.
const MAX_IGNORED_NAMED: usize = 6;

/// One `FILE.tfx FOLLOW RADIUS TIP_SEPARATION SIM_FILE [NAME]` line.
#[derive(Clone, Debug, PartialEq)]
pub struct Section {
    pub file: String,
    pub follow_per_guide: u32,
    pub radius: f32,
    pub tip_separation: f32,
    pub name: Option<String>,
    /// 1-based line number, for messages.
    pub line: usize,
}

/// What a project file says, before any `.tfx` is read.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Project {
    pub sections: Vec<Section>,
    pub shading: ShadingHints,
    /// First words of the lines we did not use, in order of first appearance.
    pub ignored: Vec<String>,
    /// Shading lines whose values could not be used.
    pub bad_shading_lines: Vec<usize>,
}

/// Parses a project held in `text`, reads its `.tfx` files (relative to `path`'s folder)
/// and grows the follow strands.
pub fn read(path: &Path, text: &str) -> Result<(HairStyle, LoadReport), LoadError> {
    let project = parse(text).map_err(|problem| LoadError::new(path, problem))?;
    if project.sections.is_empty() {
        return Err(LoadError::new(
            path,
            "no hair sections (lines like `FILE.tfx FOLLOW RADIUS TIP_SEPARATION SIM_FILE [NAME]`)",
        ));
    }
    let folder = path.parent().unwrap_or(Path::new(""));
    let color = project.shading.color;
    let mut style = HairStyle {
        name: file_stem(path),
        strand_segments: Vec::new(),
        points: Vec::new(),
        thickness: None,
        transparency: None,
        colors: None,
        default_thickness: DEFAULT_THICKNESS,
        default_transparency: 0.0,
        default_color: color.unwrap_or(DEFAULT_COLOR),
        info: format!("TressFX project: {} sections", project.sections.len()),
        shading: project.shading.clone(),
    };
    let mut report = LoadReport::default();
    let (mut guides, mut follows) = (0usize, 0usize);
    for (index, section) in project.sections.iter().enumerate() {
        let (grown, section_guides) = load_section(
            path,
            folder,
            index,
            section,
            style.points.len() as u64,
            &mut report,
        )?;
        guides += section_guides;
        follows += grown.strands() - section_guides;
        style
            .strand_segments
            .extend_from_slice(&grown.strand_segments);
        style.points.extend_from_slice(&grown.points);
    }
    report.notes.push(format!(
        "{} guide + {} follow strands from {} sections",
        thousands(guides as u64),
        thousands(follows as u64),
        project.sections.len()
    ));
    if !project.ignored.is_empty() {
        report.notes.push(ignored_note(&project.ignored));
    }
    if !project.bad_shading_lines.is_empty() {
        report.notes.push(format!(
            "ignored unreadable shading values on lines {:?}",
            project.bad_shading_lines
        ));
    }
    finish(path, style, report)
}

/// Reads one section's `.tfx` and grows its follow strands; returns them and the guide
/// count. Errors name the `.tfx` file.
fn load_section(
    project: &Path,
    folder: &Path,
    index: usize,
    section: &Section,
    points_so_far: u64,
    report: &mut LoadReport,
) -> Result<(HairStyle, usize), LoadError> {
    let file: PathBuf = folder.join(&section.file);
    let context = |e: LoadError| LoadError {
        problem: format!(
            "{} (hair section on line {} of {})",
            e.problem,
            section.line,
            project.display()
        ),
        ..e
    };
    let bytes = read_file(&file).map_err(context)?;
    let (guides, sub) = tfx::read(&file, &bytes).map_err(context)?;
    report.dropped_strands += sub.dropped_strands;
    report.notes.extend(
        sub.notes
            .into_iter()
            .map(|n| format!("{}: {n}", section.file)),
    );

    // Refuse before generating: a two-line project must not be able to exhaust memory.
    let total = (guides.points.len() as u64)
        .checked_mul(1 + section.follow_per_guide as u64)
        .and_then(|n| n.checked_add(points_so_far));
    if !matches!(total, Some(n) if n <= MAX_POINTS) {
        return Err(context(LoadError::new(
            &file,
            format!(
                "{} follow strands per guide would exceed the limit of {} points",
                thousands(section.follow_per_guide as u64),
                thousands(MAX_POINTS)
            ),
        )));
    }
    let seed = FOLLOW_SEED.wrapping_add(index as u64);
    let grown = generate_follow_strands(
        &guides,
        section.follow_per_guide,
        section.radius,
        section.tip_separation,
        seed,
    );
    Ok((grown, guides.strands()))
}

fn ignored_note(ignored: &[String]) -> String {
    let mut names: Vec<&str> = ignored
        .iter()
        .take(MAX_IGNORED_NAMED)
        .map(String::as_str)
        .collect();
    if ignored.len() > MAX_IGNORED_NAMED {
        names.push("…");
    }
    format!(
        "ignored {} unused keys: {}",
        ignored.len(),
        names.join(", ")
    )
}

/// Parses the text of a project. Only malformed hair-section lines are errors: everything
/// else that is not understood is collected in `ignored`, as TressFX itself ignores it.
pub fn parse(text: &str) -> Result<Project, String> {
    let mut project = Project::default();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let mut words = raw.split_whitespace();
        let Some(key) = words.next() else { continue };
        if key.starts_with('#') {
            continue;
        }
        let rest: Vec<&str> = words.collect();
        if key.to_ascii_lowercase().ends_with(".tfx") {
            project.sections.push(parse_section(key, &rest, line)?);
        } else if key == "hairColor" {
            match parse_floats::<3>(&rest) {
                Some([r, g, b]) => project.shading.color = Some(Vec3::new(r, g, b)),
                None => project.bad_shading_lines.push(line),
            }
        } else if key == "Ex1" {
            match parse_floats::<1>(&rest) {
                Some([e]) => project.shading.specular_exponent = Some(e),
                None => project.bad_shading_lines.push(line),
            }
        } else {
            let key = printable(key);
            if !project.ignored.contains(&key) {
                project.ignored.push(key);
            }
        }
    }
    Ok(project)
}

fn parse_section(file: &str, rest: &[&str], line: usize) -> Result<Section, String> {
    let usage = "expected `FILE.tfx FOLLOW RADIUS TIP_SEPARATION SIM_FILE [NAME]`";
    let [follow, radius, tip, ..] = rest else {
        return Err(format!("line {line}: incomplete hair section, {usage}"));
    };
    let bad = |what: &str, word: &str| {
        format!(
            "line {line}: {what} {} is not valid, {usage}",
            printable(word)
        )
    };
    let follow_per_guide: u32 = follow.parse().map_err(|_| bad("follow count", follow))?;
    let radius: f32 = radius
        .parse()
        .ok()
        .filter(|r: &f32| r.is_finite() && *r >= 0.0)
        .ok_or_else(|| bad("radius", radius))?;
    let tip_separation: f32 = tip
        .parse()
        .ok()
        .filter(|t: &f32| t.is_finite())
        .ok_or_else(|| bad("tip separation", tip))?;
    Ok(Section {
        file: file.to_string(),
        follow_per_guide,
        radius,
        tip_separation,
        name: rest.get(4).map(|s| s.to_string()),
        line,
    })
}

/// Exactly N finite numbers.
fn parse_floats<const N: usize>(words: &[&str]) -> Option<[f32; N]> {
    if words.len() != N {
        return None;
    }
    let mut out = [0.0; N];
    for (slot, word) in out.iter_mut().zip(words) {
        *slot = word.parse().ok().filter(|v: &f32| v.is_finite())?;
    }
    Some(out)
}

/// A word from the file, quoted and escaped so a message stays on one readable line.
fn printable(word: &str) -> String {
    let short: String = word.chars().take(40).collect();
    format!("{:?}", short)
}

/// Returns `guides` followed by `per_guide` follow strands for each guide (grouped by
/// guide), grown as TressFX 3.1 does: a random offset `o = a·t0 + b·t1` with a, b uniform
/// in [-radius, radius] and t0, t1 unit vectors orthogonal to the guide's first segment and
/// to each other; vertex k of n gets `guide[k] + o · (1 + tip_separation · k / n)`.
/// Per-point attributes of a guide are copied to its followers. Deterministic for a seed.
///
/// Allocates the whole result up front: callers reading untrusted counts must bound
/// `guides.points.len() × (1 + per_guide)` first, as `read` does with `MAX_POINTS`.
pub fn generate_follow_strands(
    guides: &HairStyle,
    per_guide: u32,
    radius: f32,
    tip_separation: f32,
    seed: u64,
) -> HairStyle {
    let per_guide = per_guide as usize;
    let copies = 1 + per_guide;
    let mut out = HairStyle {
        strand_segments: Vec::with_capacity(guides.strands() * copies),
        points: Vec::with_capacity(guides.points.len() * copies),
        thickness: guides
            .thickness
            .as_ref()
            .map(|v| Vec::with_capacity(v.len() * copies)),
        transparency: guides
            .transparency
            .as_ref()
            .map(|v| Vec::with_capacity(v.len() * copies)),
        colors: guides
            .colors
            .as_ref()
            .map(|v| Vec::with_capacity(v.len() * copies)),
        ..without_arrays(guides)
    };
    append_all(&mut out, guides);
    if per_guide == 0 {
        return out;
    }

    let mut rng = Rng::new(seed);
    let offsets = guides.strand_offsets();
    for (strand, range) in offsets.windows(2).enumerate() {
        let guide = &guides.points[range[0]..range[1]];
        let (t0, t1) = root_direction(guide).any_orthonormal_pair();
        let n = guide.len() as f32;
        for _ in 0..per_guide {
            let offset = t0 * rng.range(-radius, radius) + t1 * rng.range(-radius, radius);
            out.strand_segments.push(guides.strand_segments[strand]);
            out.points.extend(
                guide
                    .iter()
                    .enumerate()
                    .map(|(k, &p)| p + offset * (1.0 + tip_separation * k as f32 / n)),
            );
            copy_attributes(&mut out, guides, range[0]..range[1]);
        }
    }
    out
}

/// The guide's first segment direction; if it has zero length, the first non-degenerate
/// segment; for a strand collapsed to a point, +Y.
fn root_direction(guide: &[Vec3]) -> Vec3 {
    guide
        .windows(2)
        .find_map(|w| (w[1] - w[0]).try_normalize())
        .unwrap_or(Vec3::Y)
}

fn append_all(out: &mut HairStyle, src: &HairStyle) {
    out.strand_segments.extend_from_slice(&src.strand_segments);
    out.points.extend_from_slice(&src.points);
    copy_attributes(out, src, 0..src.points.len());
}

fn copy_attributes(out: &mut HairStyle, src: &HairStyle, range: std::ops::Range<usize>) {
    if let (Some(dst), Some(src)) = (out.thickness.as_mut(), src.thickness.as_ref()) {
        dst.extend_from_slice(&src[range.clone()]);
    }
    if let (Some(dst), Some(src)) = (out.transparency.as_mut(), src.transparency.as_ref()) {
        dst.extend_from_slice(&src[range.clone()]);
    }
    if let (Some(dst), Some(src)) = (out.colors.as_mut(), src.colors.as_ref()) {
        dst.extend_from_slice(&src[range]);
    }
}

/// `style`'s scalar fields with empty geometry, for building a derived style.
fn without_arrays(style: &HairStyle) -> HairStyle {
    HairStyle {
        name: style.name.clone(),
        strand_segments: Vec::new(),
        points: Vec::new(),
        thickness: None,
        transparency: None,
        colors: None,
        default_thickness: style.default_thickness,
        default_transparency: style.default_transparency,
        default_color: style.default_color,
        info: style.info.clone(),
        shading: style.shading.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn guide_style() -> HairStyle {
        HairStyle {
            name: "g".into(),
            strand_segments: vec![3, 2],
            points: vec![
                Vec3::ZERO,
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(0.0, 2.0, 0.0),
                Vec3::new(0.0, 3.0, 0.0),
                Vec3::new(5.0, 0.0, 0.0),
                Vec3::new(5.0, 0.0, 0.0), // zero-length first segment
                Vec3::new(5.0, 0.0, 2.0),
            ],
            thickness: Some(vec![0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]),
            transparency: None,
            colors: None,
            default_thickness: 0.042,
            default_transparency: 0.0,
            default_color: Vec3::ONE,
            info: String::new(),
            shading: ShadingHints::default(),
        }
    }

    #[test]
    fn follow_strands_follow_the_formula() {
        let guides = guide_style();
        let (radius, tip) = (0.4, 5.0);
        let out = generate_follow_strands(&guides, 4, radius, tip, 9);
        assert_eq!(out.strands(), 10);
        assert_eq!(out.strand_segments, vec![3, 2, 3, 3, 3, 3, 2, 2, 2, 2]);
        assert!(super::super::validate(&out).is_ok());
        assert_eq!(&out.points[..7], &guides.points[..]);
        assert_eq!(out.thickness.as_ref().unwrap()[7..11], [0.1, 0.2, 0.3, 0.4]);
        let offsets = out.strand_offsets();
        for (f, guide_range) in [(2, 0..4), (6, 4..7)] {
            let follow = &out.points[offsets[f]..offsets[f + 1]];
            let guide = &guides.points[guide_range];
            let dir = root_direction(guide);
            let n = guide.len() as f32;
            // The root offset is orthogonal to the first (non-degenerate) segment, within the square.
            let o = follow[0] - guide[0];
            assert!(o.dot(dir).abs() < 1e-5, "{o} vs {dir}");
            assert!(o.length() <= radius * 2f32.sqrt() + 1e-5);
            for k in 0..guide.len() {
                let expected = guide[k] + o * (1.0 + tip * k as f32 / n);
                assert!((follow[k] - expected).length() < 1e-4);
            }
        }
    }

    #[test]
    fn follow_strands_are_deterministic() {
        let a = generate_follow_strands(&guide_style(), 3, 1.0, 1.0, 5);
        let b = generate_follow_strands(&guide_style(), 3, 1.0, 1.0, 5);
        let c = generate_follow_strands(&guide_style(), 3, 1.0, 1.0, 6);
        assert_eq!(a, b);
        assert_ne!(a.points, c.points);
        assert_eq!(
            generate_follow_strands(&guide_style(), 0, 1.0, 1.0, 5),
            guide_style()
        );
    }

    #[test]
    fn parses_sections_and_shading() {
        let text = "version 3.0\n# comment\n\nfront.tfx 4 0.4 5.0 front.tfxsim front-and-top\n\
                    side.TFX 0 1 0 side.tfxsim\nhairColor 0.647 0.420 0.275\nEx1 80\nKs1 0.1\nlightPos 1 2 3\nKs1 4";
        let p = parse(text).unwrap();
        assert_eq!(p.sections.len(), 2);
        assert_eq!(
            p.sections[0],
            Section {
                file: "front.tfx".into(),
                follow_per_guide: 4,
                radius: 0.4,
                tip_separation: 5.0,
                name: Some("front-and-top".into()),
                line: 4
            }
        );
        assert_eq!(p.sections[1].name, None);
        assert_eq!(p.shading.color, Some(Vec3::new(0.647, 0.420, 0.275)));
        assert_eq!(p.shading.specular_exponent, Some(80.0));
        assert_eq!(p.ignored, vec!["\"version\"", "\"Ks1\"", "\"lightPos\""]);
    }

    #[test]
    fn bad_shading_values_are_noted_not_fatal() {
        let p = parse("hairColor 1 2\nEx1 lots\nhairColor 1 2 NaN").unwrap();
        assert_eq!(p.shading, ShadingHints::default());
        assert_eq!(p.bad_shading_lines, vec![1, 2, 3]);
    }

    fn error(text: &str) -> String {
        let err = read(Path::new("/nowhere/p.tfxproj"), text).unwrap_err();
        let msg = err.to_string();
        assert!(!msg.contains('\n'), "{msg}");
        msg
    }

    #[test]
    fn malformed_sections() {
        let cases = [
            ("a.tfx 4 0.4", "line 1: incomplete hair section"),
            (
                "a.tfx four 0.4 5 s",
                "line 1: follow count \"four\" is not valid",
            ),
            ("a.tfx -1 0.4 5 s", "follow count \"-1\""),
            ("\n\na.tfx 4 -0.4 5 s", "line 3: radius \"-0.4\""),
            ("a.tfx 4 0.4 inf s", "tip separation \"inf\""),
            ("a.tfx 99999999999 0.4 1 s", "follow count"),
        ];
        for (text, expected) in cases {
            let msg = error(text);
            assert!(msg.starts_with("/nowhere/p.tfxproj: "), "{msg}");
            assert!(msg.contains(expected), "{text:?} gave {msg}");
        }
    }

    #[test]
    fn no_sections() {
        assert!(error("").contains("no hair sections"));
        assert!(error("# only a comment\nhairColor 1 1 1\n").contains("no hair sections"));
    }

    #[test]
    fn missing_tfx_names_the_tfx_file() {
        let msg = error("hairColor 1 0 0\nmissing.tfx 4 0.4 5 m.tfxsim");
        assert!(
            msg.starts_with("/nowhere/missing.tfx: cannot read: "),
            "{msg}"
        );
        assert!(
            msg.ends_with("(hair section on line 2 of /nowhere/p.tfxproj)"),
            "{msg}"
        );
    }

    #[test]
    fn broken_tfx_names_the_tfx_file() {
        let dir = std::env::temp_dir().join(format!("vkhr-tfxproj-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("good.tfx"), tfx::tests::v3(2, 3)).unwrap();
        std::fs::write(dir.join("bad.tfx"), &tfx::tests::v3(2, 3)[..300]).unwrap();
        let project = dir.join("p.tfxproj");
        let (style, report) =
            read(&project, "good.tfx 2 0.5 1 s\nhairColor 0.5 0.25 0\nEx1 30").unwrap();
        assert_eq!(style.strands(), 6);
        assert_eq!(style.default_color, Vec3::new(0.5, 0.25, 0.0));
        assert_eq!(style.shading.specular_exponent, Some(30.0));
        assert_eq!(style.name, "p");
        assert_eq!(
            report.notes,
            vec!["2 guide + 4 follow strands from 1 sections"]
        );
        let err = read(&project, "good.tfx 2 0.5 1 s\nbad.tfx 2 0.5 1 s").unwrap_err();
        assert_eq!(err.path, dir.join("bad.tfx").display().to_string());
        assert!(err.problem.contains("needs 368 bytes"), "{err}");
        let err = read(&project, "good.tfx 100000000 0.5 1 s").unwrap_err();
        assert!(err.to_string().contains("would exceed the limit"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
