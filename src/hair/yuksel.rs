//! Cem Yuksel's `.hair` format: a 128-byte header followed by the arrays its bit field names.
//!
//! Besides the five standard arrays we accept the reference program's extensions (bit 5:
//! tangents, bit 6: line indices, bit 7: a bounding box in the last 24 bytes of the info
//! field). We skip them, since `prepare` derives all three, and never write them.

use super::bytes::{
    array_bytes, put_f32, put_u16, put_u32, put_vec3, thousands, ReadError, Reader,
};
use super::{finish, validate, HairStyle, LoadError, LoadReport, ShadingHints};
use std::path::Path;

const SIGNATURE: &[u8; 4] = b"HAIR";
const HEADER_BYTES: usize = 128;
const INFO_OFFSET: usize = 40;
const INFO_BYTES: usize = 88;
/// With the bbox extension the info text shrinks to 64 bytes; the box takes the other 24.
const INFO_BYTES_WITH_BBOX: usize = 64;
/// A segments array stores `u16`s.
const MAX_ARRAY_SEGMENTS: u32 = u16::MAX as u32;

const HAS_SEGMENTS: u32 = 1 << 0;
const HAS_POINTS: u32 = 1 << 1;
const HAS_THICKNESS: u32 = 1 << 2;
const HAS_TRANSPARENCY: u32 = 1 << 3;
const HAS_COLORS: u32 = 1 << 4;
const HAS_TANGENTS: u32 = 1 << 5;
const HAS_INDICES: u32 = 1 << 6;
const HAS_BBOX: u32 = 1 << 7;
const KNOWN_FLAGS: u32 = (1 << 8) - 1;

/// The fixed part of the file.
struct Header {
    strands: u32,
    points: u32,
    flags: u32,
    default_segments: u32,
    default_thickness: f32,
    default_transparency: f32,
    default_color: glam::Vec3,
    info: String,
}

/// Parses a `.hair` file held in `bytes`; `path` only names the file in messages and
/// gives the style its name (the file stem).
pub fn read(path: &Path, bytes: &[u8]) -> Result<(HairStyle, LoadReport), LoadError> {
    let fail = |problem: String| LoadError::new(path, problem);
    let header = read_header(bytes).map_err(fail)?;
    check_counts(&header, bytes.len()).map_err(fail)?;

    let mut report = LoadReport::default();
    let mut r = Reader::at(bytes, HEADER_BYTES);
    let io = |e: ReadError| LoadError::new(path, e.to_string());
    let n = header.points as u64;

    let strand_segments = if header.flags & HAS_SEGMENTS != 0 {
        let segments = r
            .u16_vec("segments array", header.strands as u64)
            .map_err(io)?;
        check_segment_sum(&segments, header.points).map_err(fail)?;
        segments
    } else {
        // check_counts has verified strands × (default + 1) == points.
        vec![header.default_segments; header.strands as usize]
    };
    let points = r.vec3_vec("points array", n).map_err(io)?;
    let thickness =
        optional(&header, HAS_THICKNESS, || r.f32_vec("thickness array", n)).map_err(io)?;
    let transparency = optional(&header, HAS_TRANSPARENCY, || {
        r.f32_vec("transparency array", n)
    })
    .map_err(io)?;
    let colors = optional(&header, HAS_COLORS, || r.vec3_vec("colors array", n)).map_err(io)?;
    skip_extensions(&header, &mut r, &mut report).map_err(io)?;

    if header.flags & !KNOWN_FLAGS != 0 {
        report.notes.push(format!(
            "ignored unknown array flags {:#x}",
            header.flags & !KNOWN_FLAGS
        ));
    }
    if r.remaining() > 0 {
        report.notes.push(format!(
            "ignored {} trailing bytes",
            thousands(r.remaining() as u64)
        ));
    }

    let style = HairStyle {
        name: file_stem(path),
        strand_segments,
        points,
        thickness,
        transparency,
        colors,
        default_thickness: header.default_thickness,
        default_transparency: header.default_transparency,
        default_color: header.default_color,
        info: header.info,
        shading: ShadingHints::default(),
    };
    finish(path, style, report)
}

fn read_header(bytes: &[u8]) -> Result<Header, String> {
    if bytes.len() < SIGNATURE.len() || &bytes[..4] != SIGNATURE {
        let found = &bytes[..bytes.len().min(4)];
        return Err(format!(
            "not a .hair file (signature {}, expected \"HAIR\")",
            escape(found)
        ));
    }
    if bytes.len() < HEADER_BYTES {
        return Err(format!(
            "truncated header: the file has {} bytes, a .hair header needs {HEADER_BYTES}",
            bytes.len()
        ));
    }
    // The length check above puts every field below in bounds.
    let u32_at =
        |at: usize| u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]]);
    let f32_at = |at: usize| f32::from_bits(u32_at(at));
    let flags = u32_at(12);
    let info_len = if flags & HAS_BBOX != 0 {
        INFO_BYTES_WITH_BBOX
    } else {
        INFO_BYTES
    };
    Ok(Header {
        strands: u32_at(4),
        points: u32_at(8),
        flags,
        default_segments: u32_at(16),
        default_thickness: f32_at(20),
        default_transparency: f32_at(24),
        default_color: glam::Vec3::new(f32_at(28), f32_at(32), f32_at(36)),
        info: info_text(&bytes[INFO_OFFSET..INFO_OFFSET + info_len]),
    })
}

/// The info field is zero padded; a full field has no terminator.
fn info_text(field: &[u8]) -> String {
    let end = field.iter().position(|&b| b == 0).unwrap_or(field.len());
    String::from_utf8_lossy(&field[..end]).into_owned()
}

/// Checks the header's counts against each other and against the file length, before any
/// array is allocated. All sizes are computed in u64 with checked arithmetic.
fn check_counts(h: &Header, file_len: usize) -> Result<(), String> {
    if h.strands == 0 {
        return Err("no strands (the header's strand count is 0)".into());
    }
    if h.flags & HAS_POINTS == 0 {
        return Err(
            "no points array (bit 2 of the array flags is clear), so nothing to draw".into(),
        );
    }
    let (strands, points) = (h.strands as u64, h.points as u64);
    if h.flags & HAS_SEGMENTS == 0 {
        // No overflow possible: both factors are below 2^33.
        let implied = strands * (h.default_segments as u64 + 1);
        if implied != points {
            return Err(format!(
                "{} strands × ({} default segments + 1) = {} points, but the header says {}",
                thousands(strands),
                thousands(h.default_segments as u64),
                thousands(implied),
                thousands(points)
            ));
        }
    } else if points < strands {
        // Every strand has at least one point, so this can never add up.
        return Err(format!(
            "{} strands need at least as many points, but the header says {}",
            thousands(strands),
            thousands(points)
        ));
    }
    let needed = required_bytes(h).map_err(|e| e.to_string())?;
    if needed > file_len as u64 {
        return Err(format!(
            "needs {} bytes for {} strands and {} points ({}) but the file has {}",
            thousands(needed),
            thousands(strands),
            thousands(points),
            array_names(h.flags),
            thousands(file_len as u64)
        ));
    }
    Ok(())
}

/// Header plus every array the flags announce.
fn required_bytes(h: &Header) -> Result<u64, ReadError> {
    let (strands, points) = (h.strands as u64, h.points as u64);
    let segments = points.saturating_sub(strands);
    let arrays: [(u32, &'static str, u64, u64); 7] = [
        (HAS_SEGMENTS, "segments array", strands, 2),
        (HAS_POINTS, "points array", points, 12),
        (HAS_THICKNESS, "thickness array", points, 4),
        (HAS_TRANSPARENCY, "transparency array", points, 4),
        (HAS_COLORS, "colors array", points, 12),
        (HAS_TANGENTS, "tangents array", points, 12),
        (HAS_INDICES, "indices array", segments, 8),
    ];
    let mut total = HEADER_BYTES as u64;
    for (flag, what, count, size) in arrays {
        if h.flags & flag != 0 {
            let bytes = array_bytes(what, count, size)?;
            total = total
                .checked_add(bytes)
                .ok_or(ReadError::Overflow { what, count, size })?;
        }
    }
    Ok(total)
}

fn array_names(flags: u32) -> String {
    let names = [
        (HAS_SEGMENTS, "segments"),
        (HAS_POINTS, "points"),
        (HAS_THICKNESS, "thickness"),
        (HAS_TRANSPARENCY, "transparency"),
        (HAS_COLORS, "colors"),
        (HAS_TANGENTS, "tangents"),
        (HAS_INDICES, "indices"),
    ];
    let present: Vec<&str> = names
        .iter()
        .filter(|(f, _)| flags & f != 0)
        .map(|(_, n)| *n)
        .collect();
    present.join(", ")
}

fn check_segment_sum(segments: &[u32], points: u32) -> Result<(), String> {
    let implied: u64 = segments.iter().map(|&s| s as u64 + 1).sum();
    if implied != points as u64 {
        return Err(format!(
            "the segments array adds up to {} points but the header says {}",
            thousands(implied),
            thousands(points as u64)
        ));
    }
    Ok(())
}

fn optional<T>(
    h: &Header,
    flag: u32,
    read: impl FnOnce() -> Result<Vec<T>, ReadError>,
) -> Result<Option<Vec<T>>, ReadError> {
    if h.flags & flag != 0 {
        read().map(Some)
    } else {
        Ok(None)
    }
}

/// The reference's extension arrays: `prepare` regenerates them, so we only step over them
/// (their sizes were already checked against the file length).
fn skip_extensions(h: &Header, r: &mut Reader, report: &mut LoadReport) -> Result<(), ReadError> {
    let segments = (h.points as u64).saturating_sub(h.strands as u64);
    let mut skipped = Vec::new();
    if h.flags & HAS_TANGENTS != 0 {
        r.take_array("tangents array", h.points as u64, 12)?;
        skipped.push("tangents");
    }
    if h.flags & HAS_INDICES != 0 {
        r.take_array("indices array", segments, 8)?;
        skipped.push("indices");
    }
    if h.flags & HAS_BBOX != 0 {
        skipped.push("bounding box");
    }
    if !skipped.is_empty() {
        report.notes.push(format!(
            "ignored stored {} (recomputed)",
            skipped.join(", ")
        ));
    }
    Ok(())
}

/// Bytes shown in a message: printable ASCII as is, everything else escaped.
fn escape(bytes: &[u8]) -> String {
    format!("\"{}\"", bytes.escape_ascii())
}

pub(crate) fn file_stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Serialises `style` as a `.hair` file.
///
/// Writes a segments array only when strands differ in segment count, and each optional
/// per-point array only when the style has it. The info text is truncated (at a character
/// boundary) to the 88-byte field. Reading the result gives back an identical style, except
/// that the reader names it after the file and `shading` (which the format cannot hold) is
/// reset.
pub fn write(style: &HairStyle) -> Result<Vec<u8>, String> {
    validate(style)?;
    let strands =
        u32::try_from(style.strands()).map_err(|_| "too many strands for a .hair file")?;
    let points =
        u32::try_from(style.points.len()).map_err(|_| "too many points for a .hair file")?;
    let first = style.strand_segments[0];
    let uniform = style.strand_segments.iter().all(|&s| s == first);
    if !uniform {
        if let Some((i, &s)) = style
            .strand_segments
            .iter()
            .enumerate()
            .find(|(_, &s)| s > MAX_ARRAY_SEGMENTS)
        {
            return Err(format!(
                "strand {i} has {} segments; a .hair segments array holds at most {}",
                thousands(s as u64),
                thousands(MAX_ARRAY_SEGMENTS as u64)
            ));
        }
    }

    let mut flags = HAS_POINTS;
    let mut set = |present: bool, flag: u32| {
        if present {
            flags |= flag;
        }
    };
    set(!uniform, HAS_SEGMENTS);
    set(style.thickness.is_some(), HAS_THICKNESS);
    set(style.transparency.is_some(), HAS_TRANSPARENCY);
    set(style.colors.is_some(), HAS_COLORS);

    let mut out = Vec::with_capacity(written_size(style, uniform));
    out.extend_from_slice(SIGNATURE);
    put_u32(&mut out, strands);
    put_u32(&mut out, points);
    put_u32(&mut out, flags);
    put_u32(&mut out, first);
    put_f32(&mut out, style.default_thickness);
    put_f32(&mut out, style.default_transparency);
    put_vec3(&mut out, style.default_color);
    out.extend_from_slice(&info_field(&style.info));

    if !uniform {
        for &s in &style.strand_segments {
            put_u16(&mut out, s as u16); // checked against MAX_ARRAY_SEGMENTS above
        }
    }
    for &p in &style.points {
        put_vec3(&mut out, p);
    }
    for &t in style.thickness.iter().flatten() {
        put_f32(&mut out, t);
    }
    for &t in style.transparency.iter().flatten() {
        put_f32(&mut out, t);
    }
    for &c in style.colors.iter().flatten() {
        put_vec3(&mut out, c);
    }
    Ok(out)
}

fn written_size(style: &HairStyle, uniform: bool) -> usize {
    let n = style.points.len();
    let mut size = HEADER_BYTES + n * 12;
    if !uniform {
        size += style.strands() * 2;
    }
    size += style.thickness.as_ref().map_or(0, |_| n * 4);
    size += style.transparency.as_ref().map_or(0, |_| n * 4);
    size += style.colors.as_ref().map_or(0, |_| n * 12);
    size
}

/// The info text, cut at a character boundary to fit and zero padded to 88 bytes.
fn info_field(info: &str) -> [u8; INFO_BYTES] {
    let mut end = info.len().min(INFO_BYTES);
    while !info.is_char_boundary(end) {
        end -= 1;
    }
    let mut field = [0u8; INFO_BYTES];
    field[..end].copy_from_slice(&info.as_bytes()[..end]);
    field
}

/// `write`, then save to `path`.
pub fn write_file(style: &HairStyle, path: &Path) -> Result<(), LoadError> {
    let bytes = write(style).map_err(|problem| LoadError::new(path, problem))?;
    std::fs::write(path, bytes).map_err(|e| LoadError::new(path, format!("cannot write: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    fn path() -> &'static Path {
        Path::new("test.hair")
    }

    /// Three strands with mixed segment counts (2, 1, 3) and every optional array.
    fn sample(mixed: bool, optional: bool) -> HairStyle {
        let strand_segments = if mixed { vec![2, 1, 3] } else { vec![2, 2, 2] };
        let n: usize = strand_segments.iter().map(|&s| s as usize + 1).sum();
        let points = (0..n)
            .map(|i| Vec3::new(i as f32, (i * i) as f32 * 0.5, -(i as f32) * 0.25))
            .collect();
        let per_point = |f: fn(usize) -> f32| (0..n).map(f).collect::<Vec<f32>>();
        HairStyle {
            name: "test".into(),
            strand_segments,
            points,
            thickness: optional.then(|| per_point(|i| 0.01 * i as f32)),
            transparency: optional.then(|| per_point(|i| 0.05 * i as f32)),
            colors: optional.then(|| {
                (0..n)
                    .map(|i| Vec3::new(0.1, 0.02 * i as f32, 0.9))
                    .collect()
            }),
            default_thickness: 0.07,
            default_transparency: 0.25,
            default_color: Vec3::new(0.3, 0.2, 0.1),
            info: "written by a vkhr test".into(),
            shading: ShadingHints::default(),
        }
    }

    fn roundtrip(style: &HairStyle) -> HairStyle {
        let bytes = write(style).unwrap();
        let (back, report) = read(path(), &bytes).unwrap();
        assert!(report.notes.is_empty(), "{:?}", report.notes);
        back
    }

    #[test]
    fn roundtrip_with_and_without_optional_arrays() {
        for mixed in [false, true] {
            for optional in [false, true] {
                let style = sample(mixed, optional);
                assert_eq!(
                    roundtrip(&style),
                    style,
                    "mixed={mixed} optional={optional}"
                );
            }
        }
    }

    #[test]
    fn roundtrip_each_optional_array_alone() {
        let full = sample(true, true);
        let bare = sample(true, false);
        let variants = [
            HairStyle {
                thickness: full.thickness.clone(),
                ..bare.clone()
            },
            HairStyle {
                transparency: full.transparency.clone(),
                ..bare.clone()
            },
            HairStyle {
                colors: full.colors.clone(),
                ..bare.clone()
            },
        ];
        for style in variants {
            assert_eq!(roundtrip(&style), style);
        }
    }

    #[test]
    fn writer_uses_default_segments_when_uniform() {
        let bytes = write(&sample(false, false)).unwrap();
        let flags = u32::from_le_bytes(bytes[12..16].try_into().unwrap());
        assert_eq!(flags, HAS_POINTS);
        assert_eq!(u32::from_le_bytes(bytes[16..20].try_into().unwrap()), 2);
        assert_eq!(bytes.len(), HEADER_BYTES + 9 * 12);
        let mixed = write(&sample(true, true)).unwrap();
        let flags = u32::from_le_bytes(mixed[12..16].try_into().unwrap());
        assert_eq!(
            flags,
            HAS_SEGMENTS | HAS_POINTS | HAS_THICKNESS | HAS_TRANSPARENCY | HAS_COLORS
        );
    }

    #[test]
    fn info_is_truncated_at_a_char_boundary() {
        let mut style = sample(false, false);
        style.info = "é".repeat(60); // 120 bytes, two per character
        let back = roundtrip(&style);
        assert_eq!(back.info, "é".repeat(44));
        style.info = "x".repeat(88); // exactly fills the field, no terminator
        assert_eq!(roundtrip(&style).info, style.info);
    }

    #[test]
    fn name_is_the_file_stem() {
        let bytes = write(&sample(false, false)).unwrap();
        let (style, _) = read(Path::new("/some/dir/My Hair.HAIR"), &bytes).unwrap();
        assert_eq!(style.name, "My Hair");
    }

    #[test]
    fn write_rejects_long_strands_in_a_segments_array() {
        let n = 70_000usize;
        let mut style = sample(false, false);
        style.strand_segments = vec![n as u32 - 1, 1];
        style.points = (0..n + 2).map(|i| Vec3::splat(i as f32)).collect();
        let err = write(&style).unwrap_err();
        assert!(err.contains("strand 0 has 69,999 segments"), "{err}");
        // Uniform long strands need no array, so they are fine.
        style.strand_segments = vec![(n as u32 + 2) / 2 - 1; 2];
        assert_eq!(roundtrip(&style), style);
    }

    #[test]
    fn write_rejects_invalid_styles() {
        let mut style = sample(false, false);
        style.points.pop();
        assert!(write(&style).is_err());
        let mut style = sample(false, true);
        style.colors.as_mut().unwrap().pop();
        assert!(write(&style).unwrap_err().contains("colors"));
    }

    #[test]
    fn reads_reference_extensions() {
        // Points plus tangents, indices and a bbox, as the reference program writes them.
        let style = sample(false, false);
        let mut bytes = write(&style).unwrap();
        let flags = HAS_POINTS | HAS_TANGENTS | HAS_INDICES | HAS_BBOX;
        bytes[12..16].copy_from_slice(&flags.to_le_bytes());
        bytes[INFO_OFFSET + 64..INFO_OFFSET + 88].copy_from_slice(&[0x3f; 24]);
        bytes.resize(bytes.len() + 9 * 12 + 6 * 8, 0);
        let (back, report) = read(path(), &bytes).unwrap();
        assert_eq!(back.points, style.points);
        assert_eq!(back.info, style.info);
        assert_eq!(
            report.notes,
            vec!["ignored stored tangents, indices, bounding box (recomputed)"]
        );
        // The extension arrays are size-checked like the others.
        bytes.truncate(bytes.len() - 1);
        assert!(read(path(), &bytes).unwrap_err().problem.contains("needs"));
    }

    // ---- bad input: each case gives a one-line error naming the file, never a panic ----

    fn error(bytes: &[u8]) -> String {
        let err = read(path(), bytes).unwrap_err();
        let text = err.to_string();
        assert!(text.starts_with("test.hair: "), "{text}");
        assert!(!text.contains('\n'), "{text}");
        text
    }

    fn set_u32(bytes: &mut [u8], at: usize, v: u32) {
        bytes[at..at + 4].copy_from_slice(&v.to_le_bytes());
    }

    #[test]
    fn bad_signature() {
        let mut bytes = write(&sample(false, false)).unwrap();
        bytes[0..4].copy_from_slice(b"HAIX");
        assert!(error(&bytes).contains("not a .hair file"));
        assert!(error(b"").contains("not a .hair file"));
        assert!(error(b"\x00\n\xff").contains("signature \"\\x00\\n\\xff\""));
    }

    #[test]
    fn truncated_header() {
        let bytes = write(&sample(false, false)).unwrap();
        assert!(error(&bytes[..100]).contains("truncated header: the file has 100 bytes"));
    }

    #[test]
    fn truncated_arrays() {
        let bytes = write(&sample(true, true)).unwrap();
        for len in [HEADER_BYTES, HEADER_BYTES + 3, bytes.len() - 1] {
            let msg = error(&bytes[..len]);
            assert!(
                msg.contains("needs") && msg.contains("but the file has"),
                "{msg}"
            );
        }
    }

    #[test]
    fn zero_strands() {
        let mut bytes = write(&sample(false, false)).unwrap();
        set_u32(&mut bytes, 4, 0);
        assert!(error(&bytes).contains("no strands"));
    }

    #[test]
    fn missing_points_array() {
        let mut bytes = write(&sample(false, false)).unwrap();
        set_u32(&mut bytes, 12, 0);
        assert!(error(&bytes).contains("no points array"));
    }

    #[test]
    fn counts_beyond_the_file() {
        let mut bytes = write(&sample(false, false)).unwrap();
        set_u32(&mut bytes, 4, 1_000_000); // strands
        set_u32(&mut bytes, 8, 3_000_000); // points
        let msg = error(&bytes);
        assert!(
            msg.contains(
                "needs 36,000,128 bytes for 1,000,000 strands and 3,000,000 points (points)"
            ),
            "{msg}"
        );
    }

    #[test]
    fn default_segments_disagree_with_point_count() {
        let mut bytes = write(&sample(false, false)).unwrap();
        set_u32(&mut bytes, 16, 5);
        assert!(error(&bytes)
            .contains("3 strands × (5 default segments + 1) = 18 points, but the header says 9"));
        set_u32(&mut bytes, 16, u32::MAX); // + 1 must not wrap to 0
        assert!(error(&bytes).contains("= 12,884,901,888 points"));
    }

    #[test]
    fn segment_counts_exceed_the_point_count() {
        let mut bytes = write(&sample(true, false)).unwrap();
        // Strand 0 claims 60,000 segments: far more than the 9 points.
        bytes[HEADER_BYTES..HEADER_BYTES + 2].copy_from_slice(&60_000u16.to_le_bytes());
        assert!(error(&bytes).contains("adds up to 60,007 points but the header says 9"));
        // A sum that falls short is just as wrong.
        bytes[HEADER_BYTES..HEADER_BYTES + 2].copy_from_slice(&0u16.to_le_bytes());
        assert!(error(&bytes).contains("adds up to 7 points"));
        // More strands than points can never add up.
        let mut bytes = write(&sample(true, false)).unwrap();
        set_u32(&mut bytes, 8, 2);
        assert!(error(&bytes).contains("3 strands need at least as many points"));
    }

    #[test]
    fn sizes_that_overflow_32_bit_arithmetic() {
        // 0x15555556 × 12 = 0x1_0000_0008: in 32 bits that wraps to 8 bytes, which a naive
        // reader would find in the file. We compute in 64 bits and see 4.3 GB missing.
        let mut bytes = write(&sample(false, false)).unwrap();
        set_u32(&mut bytes, 4, 1);
        set_u32(&mut bytes, 8, 0x1555_5556);
        set_u32(&mut bytes, 16, 0x1555_5555);
        let msg = error(&bytes);
        assert!(msg.contains("needs 4,294,967,432 bytes"), "{msg}");
        // All arrays at their largest still fit in u64: 2^32 × 56 bytes.
        set_u32(&mut bytes, 4, u32::MAX);
        set_u32(&mut bytes, 8, u32::MAX);
        set_u32(&mut bytes, 12, KNOWN_FLAGS);
        let msg = error(&bytes);
        assert!(
            msg.contains("needs") && msg.contains("but the file has"),
            "{msg}"
        );
    }

    #[test]
    fn nan_strands_are_dropped() {
        // validate() refuses NaN, so write a clean style and patch point 3 (in strand 1).
        let clean = sample(true, true);
        let mut bytes = write(&clean).unwrap();
        let at = HEADER_BYTES + 3 * 2 + 3 * 12;
        bytes[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
        let (back, report) = read(path(), &bytes).unwrap();
        assert_eq!(report.dropped_strands, 1);
        assert_eq!(back.strand_segments, vec![2, 3]);
        assert_eq!(back.points.len(), 7);
        assert_eq!(back.points[3], clean.points[5]);
        assert_eq!(
            back.thickness.as_ref().unwrap()[3],
            clean.thickness.as_ref().unwrap()[5]
        );
        assert_eq!(back.colors.as_ref().unwrap().len(), 7);
        // All strands non-finite: an error.
        let mut bytes = write(&sample(false, false)).unwrap();
        for s in 0..3 {
            let at = HEADER_BYTES + s * 36 + 4;
            bytes[at..at + 4].copy_from_slice(&f32::INFINITY.to_le_bytes());
        }
        assert!(error(&bytes).ends_with("no finite strands"));
    }

    #[test]
    fn non_finite_attributes_fall_back_to_defaults() {
        let mut bytes = write(&sample(false, true)).unwrap();
        let thickness_at = HEADER_BYTES + 9 * 12;
        bytes[thickness_at..thickness_at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
        bytes[20..24].copy_from_slice(&f32::INFINITY.to_le_bytes()); // default thickness
        let (back, report) = read(path(), &bytes).unwrap();
        assert_eq!(back.default_thickness, super::super::DEFAULT_THICKNESS);
        assert_eq!(back.thickness.unwrap()[0], super::super::DEFAULT_THICKNESS);
        assert_eq!(report.notes.len(), 1);
    }

    #[test]
    fn trailing_bytes_and_unknown_flags_are_noted() {
        let mut bytes = write(&sample(false, false)).unwrap();
        set_u32(&mut bytes, 12, HAS_POINTS | 1 << 20);
        bytes.extend_from_slice(&[1, 2, 3]);
        let (_, report) = read(path(), &bytes).unwrap();
        assert_eq!(
            report.notes,
            vec![
                "ignored unknown array flags 0x100000",
                "ignored 3 trailing bytes"
            ]
        );
    }
}
