//! AMD TressFX `.tfx`: strands with a constant vertex count, version 3 or 4.
//!
//! v3 has a 296-byte header and packed f32 x, y, z positions filling the rest of the file.
//! v4 has a 160-byte header whose fields give byte offsets of the arrays; positions are
//! f32 x, y, z, w (w is a simulation flag, ignored). We read only positions: the v4 UV and
//! thickness arrays have no use in the renderer, and the layout of v4 per-vertex colours is
//! not documented well enough to decode them with confidence, so they are noted and ignored
//! (their offset is still checked).

use super::bytes::{array_bytes, thousands, ReadError, Reader};
use super::yuksel::file_stem;
use super::{
    finish, HairStyle, LoadError, LoadReport, ShadingHints, DEFAULT_COLOR, DEFAULT_THICKNESS,
};
use glam::Vec3;
use std::path::Path;

const V3_HEADER_BYTES: u64 = 296;
const V4_HEADER_BYTES: u64 = 160;

/// The counts both versions start with.
struct Counts {
    strands: u32,
    vertices: u32,
}

/// Parses a `.tfx` file held in `bytes`; `path` names the file in messages and the style.
pub fn read(path: &Path, bytes: &[u8]) -> Result<(HairStyle, LoadReport), LoadError> {
    let fail = |problem: String| LoadError::new(path, problem);
    if bytes.len() < 12 {
        return Err(fail(format!(
            "truncated: the file has {} bytes, too few for a .tfx header",
            bytes.len()
        )));
    }
    let mut r = Reader::new(bytes);
    let io = |e: ReadError| e.to_string();
    let version = r.f32("version").map_err(io).map_err(fail)?;
    let counts = Counts {
        strands: r.u32("strand count").map_err(io).map_err(fail)?,
        vertices: r.u32("vertex count").map_err(io).map_err(fail)?,
    };
    let mut report = LoadReport::default();
    let points = if version == 3.0 {
        read_v3(bytes, &counts)
    } else if version == 4.0 {
        read_v4(bytes, &counts, &mut report)
    } else {
        Err(format!(
            "unsupported .tfx version {version} (expected 3.0 or 4.0)"
        ))
    }
    .map_err(fail)?;

    let style = HairStyle {
        name: file_stem(path),
        strand_segments: vec![counts.vertices - 1; counts.strands as usize],
        points,
        thickness: None,
        transparency: None,
        colors: None,
        default_thickness: DEFAULT_THICKNESS,
        default_transparency: 0.0,
        default_color: DEFAULT_COLOR,
        info: format!("TressFX v{version}"),
        shading: ShadingHints::default(),
    };
    finish(path, style, report)
}

/// Rejects counts that cannot be a strand set; returns the number of vertices.
fn check_counts(c: &Counts) -> Result<u64, String> {
    if c.strands == 0 {
        return Err("no strands (the header's strand count is 0)".into());
    }
    if c.vertices < 2 {
        return Err(format!(
            "{} vertices per strand; a strand needs at least 2",
            c.vertices
        ));
    }
    Ok(c.strands as u64 * c.vertices as u64) // < 2^64: both factors are u32
}

fn shape(c: &Counts) -> String {
    format!(
        "{} strands × {} vertices",
        thousands(c.strands as u64),
        thousands(c.vertices as u64)
    )
}

fn read_v3(bytes: &[u8], c: &Counts) -> Result<Vec<Vec3>, String> {
    let len = bytes.len() as u64;
    if len < V3_HEADER_BYTES {
        return Err(format!(
            "truncated header: the file has {} bytes, a v3 .tfx header needs {V3_HEADER_BYTES}",
            thousands(len)
        ));
    }
    let vertices = check_counts(c)?;
    let needed = array_bytes("positions", vertices, 12)
        .ok()
        .and_then(|b| b.checked_add(V3_HEADER_BYTES))
        .ok_or_else(|| {
            format!(
                "{} need more bytes than 64-bit arithmetic can count",
                shape(c)
            )
        })?;
    // v3 has no offsets: the positions must fill the file exactly, or the counts are wrong.
    if needed != len {
        let relation = if needed > len {
            "but the file has"
        } else {
            "exactly, but the file has"
        };
        return Err(format!(
            "needs {} bytes for {} {relation} {}",
            thousands(needed),
            shape(c),
            thousands(len)
        ));
    }
    Reader::at(bytes, V3_HEADER_BYTES as usize)
        .vec3_vec("positions", vertices)
        .map_err(|e| e.to_string())
}

fn read_v4(bytes: &[u8], c: &Counts, report: &mut LoadReport) -> Result<Vec<Vec3>, String> {
    let len = bytes.len() as u64;
    if len < V4_HEADER_BYTES {
        return Err(format!(
            "truncated header: the file has {} bytes, a v4 .tfx header needs {V4_HEADER_BYTES}",
            thousands(len)
        ));
    }
    let vertices = check_counts(c)?;
    let mut r = Reader::at(bytes, 12);
    let mut offset = || r.u32("header").map(u64::from).map_err(|e| e.to_string());
    let (positions, strand_uv, vertex_uv, strand_thickness, vertex_colors) =
        (offset()?, offset()?, offset()?, offset()?, offset()?);
    if positions < V4_HEADER_BYTES {
        return Err(format!(
            "position offset {positions} lies inside the {V4_HEADER_BYTES}-byte header"
        ));
    }
    // Every array the header announces must lie inside the file, even those we skip: an
    // offset past the end means the file is cut short or corrupt.
    let strands = c.strands as u64;
    let arrays = [
        ("positions", positions, vertices, 16),
        ("per-strand UVs", strand_uv, strands, 8),
        ("per-vertex UVs", vertex_uv, vertices, 8),
        ("per-strand thickness", strand_thickness, strands, 4),
    ];
    for (what, at, count, size) in arrays {
        if at != 0 {
            check_range(what, at, count, size, len, c)?;
        }
    }
    if vertex_colors != 0 {
        if vertex_colors >= len {
            return Err(format!(
                "per-vertex colours at offset {} lie past the end of the file ({} bytes)",
                thousands(vertex_colors),
                thousands(len)
            ));
        }
        report
            .notes
            .push("ignored v4 per-vertex colours (layout not documented)".into());
    }
    Reader::at(bytes, positions as usize)
        .vec4_xyz_vec("positions", vertices)
        .map_err(|e| e.to_string())
}

fn check_range(
    what: &str,
    at: u64,
    count: u64,
    size: u64,
    len: u64,
    c: &Counts,
) -> Result<(), String> {
    let end = count.checked_mul(size).and_then(|b| b.checked_add(at));
    match end {
        Some(end) if end <= len => Ok(()),
        Some(end) => Err(format!(
            "{what} for {} need bytes {}..{} but the file has {}",
            shape(c),
            thousands(at),
            thousands(end),
            thousands(len)
        )),
        None => Err(format!(
            "{what} for {} overflow 64-bit arithmetic",
            shape(c)
        )),
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    pub(crate) fn v3(strands: u32, vertices: u32) -> Vec<u8> {
        let mut bytes = vec![0u8; V3_HEADER_BYTES as usize];
        bytes[0..4].copy_from_slice(&3.0f32.to_le_bytes());
        bytes[4..8].copy_from_slice(&strands.to_le_bytes());
        bytes[8..12].copy_from_slice(&vertices.to_le_bytes());
        for i in 0..strands * vertices {
            for v in [i as f32, 1.0, -(i as f32)] {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
        }
        bytes
    }

    /// A v4 file with positions right after the header and per-strand UVs after them.
    pub(crate) fn v4(strands: u32, vertices: u32) -> Vec<u8> {
        let mut bytes = vec![0u8; V4_HEADER_BYTES as usize];
        let positions = V4_HEADER_BYTES as u32;
        let uvs = positions + strands * vertices * 16;
        for (at, v) in [(4, strands), (8, vertices), (12, positions), (16, uvs)] {
            bytes[at..at + 4].copy_from_slice(&v.to_le_bytes());
        }
        bytes[0..4].copy_from_slice(&4.0f32.to_le_bytes());
        for i in 0..strands * vertices {
            for v in [i as f32, 2.0, 0.5, 1.0] {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
        }
        bytes.resize(bytes.len() + strands as usize * 8, 0);
        bytes
    }

    fn path() -> &'static Path {
        Path::new("side.tfx")
    }

    fn error(bytes: &[u8]) -> String {
        let text = read(path(), bytes).unwrap_err().to_string();
        assert!(text.starts_with("side.tfx: "), "{text}");
        assert!(!text.contains('\n'), "{text}");
        text
    }

    fn set_u32(bytes: &mut [u8], at: usize, v: u32) {
        bytes[at..at + 4].copy_from_slice(&v.to_le_bytes());
    }

    #[test]
    fn reads_v3() {
        let (style, report) = read(path(), &v3(2, 3)).unwrap();
        assert_eq!(style.strand_segments, vec![2, 2]);
        assert_eq!(style.points[4], Vec3::new(4.0, 1.0, -4.0));
        assert_eq!(style.name, "side");
        assert!(report.notes.is_empty());
    }

    #[test]
    fn reads_v4_ignoring_w() {
        let (style, report) = read(path(), &v4(3, 4)).unwrap();
        assert_eq!(style.strands(), 3);
        assert_eq!(style.points.len(), 12);
        assert_eq!(style.points[11], Vec3::new(11.0, 2.0, 0.5));
        assert!(report.notes.is_empty());
    }

    #[test]
    fn v4_colours_are_noted() {
        let mut bytes = v4(1, 2);
        set_u32(&mut bytes, 28, 180);
        let (_, report) = read(path(), &bytes).unwrap();
        assert_eq!(report.notes.len(), 1);
        let len = bytes.len() as u32;
        set_u32(&mut bytes, 28, len);
        assert!(error(&bytes).contains("per-vertex colours at offset"));
    }

    #[test]
    fn unknown_version() {
        let mut bytes = v3(1, 2);
        bytes[0..4].copy_from_slice(&2.5f32.to_le_bytes());
        assert!(error(&bytes).contains("unsupported .tfx version 2.5 (expected 3.0 or 4.0)"));
        bytes[0..4].copy_from_slice(&f32::NAN.to_le_bytes());
        assert!(error(&bytes).contains("version NaN"));
    }

    #[test]
    fn truncated_header() {
        assert!(error(&[0u8; 5]).contains("too few for a .tfx header"));
        assert!(error(&v3(1, 2)[..200]).contains("a v3 .tfx header needs 296"));
        assert!(error(&v4(1, 2)[..100]).contains("a v4 .tfx header needs 160"));
    }

    #[test]
    fn v3_length_must_match_exactly() {
        let bytes = v3(3, 4);
        let msg = error(&bytes[..bytes.len() - 1]);
        assert!(
            msg.contains("needs 440 bytes for 3 strands × 4 vertices but the file has 439"),
            "{msg}"
        );
        let mut longer = bytes.clone();
        longer.push(0);
        assert!(error(&longer).contains("exactly, but the file has 441"));
    }

    #[test]
    fn counts_beyond_the_file() {
        let mut bytes = v3(3, 4);
        set_u32(&mut bytes, 4, 3_066);
        set_u32(&mut bytes, 8, 16);
        assert!(error(&bytes)
            .contains("needs 588,968 bytes for 3,066 strands × 16 vertices but the file has 440"));
        let mut bytes = v4(3, 4);
        set_u32(&mut bytes, 4, 1_000_000);
        assert!(error(&bytes)
            .contains("positions for 1,000,000 strands × 4 vertices need bytes 160..64,000,160"));
    }

    #[test]
    fn zero_strands_and_short_strands() {
        for make in [v3, v4] {
            let mut bytes = make(1, 2);
            set_u32(&mut bytes, 4, 0);
            assert!(error(&bytes).contains("no strands"));
            let mut bytes = make(1, 2);
            set_u32(&mut bytes, 8, 1);
            assert!(error(&bytes).contains("1 vertices per strand; a strand needs at least 2"));
        }
    }

    #[test]
    fn sizes_that_overflow() {
        // 2^30 × 4 × 12 wraps to 0 in 32 bits; a naive reader would accept a 296-byte file.
        let mut bytes = v3(1, 2);
        bytes.truncate(296);
        set_u32(&mut bytes, 4, 1 << 30);
        set_u32(&mut bytes, 8, 4);
        assert!(error(&bytes).contains("needs 51,539,607,848 bytes"));
        // u32::MAX² × 12 overflows even 64 bits.
        set_u32(&mut bytes, 4, u32::MAX);
        set_u32(&mut bytes, 8, u32::MAX);
        assert!(error(&bytes).contains("more bytes than 64-bit arithmetic can count"));
        let mut bytes = v4(1, 2);
        set_u32(&mut bytes, 4, u32::MAX);
        set_u32(&mut bytes, 8, u32::MAX);
        assert!(error(&bytes).contains("overflow 64-bit arithmetic"));
    }

    #[test]
    fn v4_offsets_are_checked() {
        let mut bytes = v4(2, 3);
        set_u32(&mut bytes, 12, 16);
        assert!(error(&bytes).contains("lies inside the 160-byte header"));
        let mut bytes = v4(2, 3);
        let len = bytes.len() as u32;
        set_u32(&mut bytes, 16, len - 15); // per-strand UVs need 16 bytes
        assert!(error(&bytes).contains("per-strand UVs"));
        let mut bytes = v4(2, 3);
        set_u32(&mut bytes, 24, u32::MAX);
        assert!(error(&bytes).contains("per-strand thickness"));
    }

    #[test]
    fn nan_strands_are_dropped() {
        let mut bytes = v3(3, 2);
        let at = V3_HEADER_BYTES as usize + 2 * 12 + 4; // strand 1, vertex 0, y
        bytes[at..at + 4].copy_from_slice(&f32::NAN.to_le_bytes());
        let (style, report) = read(path(), &bytes).unwrap();
        assert_eq!(report.dropped_strands, 1);
        assert_eq!(style.strands(), 2);
        assert_eq!(style.points[2], Vec3::new(4.0, 1.0, -4.0));
        let mut bytes = v4(1, 2);
        bytes[160..164].copy_from_slice(&f32::NEG_INFINITY.to_le_bytes());
        assert!(error(&bytes).ends_with("no finite strands"));
    }
}
