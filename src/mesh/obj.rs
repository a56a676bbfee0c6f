//! Wavefront `.obj`: `v` positions, `vn` normals and `f` faces (polygons are fanned into
//! triangles; `v`, `v/t`, `v//n` and `v/t/n` corners; negative indices count back from the
//! last element). Texture coordinates, groups, smoothing and materials are read past.
//! A vertex is one (position, normal) pair; faces without normals get smooth area-weighted
//! ones. Everything held is proportional to the file's own size.

use super::Mesh;
use crate::hair::LoadError;
use glam::Vec3;
use std::collections::HashMap;
use std::path::Path;

pub fn read(path: &Path, bytes: &[u8]) -> Result<Mesh, LoadError> {
    let text = std::str::from_utf8(bytes).map_err(|e| LoadError::new(path, format!("not UTF-8 text (byte {})", e.valid_up_to())))?;
    let mut positions: Vec<Vec3> = Vec::new();
    let mut normals: Vec<Vec3> = Vec::new();
    // Each face corner as (position index, normal index or u32::MAX).
    let mut corners: Vec<(u32, u32)> = Vec::new();
    let mut polygon: Vec<(u32, u32)> = Vec::new();
    for (number, line) in text.lines().enumerate() {
        let fail = |problem: String| LoadError::new(path, format!("line {}: {problem}", number + 1));
        let line = line.split('#').next().unwrap_or("").trim();
        let mut words = line.split_ascii_whitespace();
        let Some(keyword) = words.next() else { continue };
        match keyword {
            "v" | "vn" => {
                let mut xyz = [0.0f32; 3];
                for value in &mut xyz {
                    let word = words.next().ok_or_else(|| fail(format!("`{keyword}` needs 3 numbers")))?;
                    *value = word.parse().map_err(|_| fail(format!("`{word}` is not a number")))?;
                    if !value.is_finite() {
                        return Err(fail(format!("`{word}` is not a finite number")));
                    }
                    if f64::from(value.abs()) > crate::hair::MAX_COORDINATE {
                        return Err(fail(format!("`{word}` is beyond the limit of ±{:e}", crate::hair::MAX_COORDINATE)));
                    }
                }
                // `v x y z w` and vertex colours after xyz are allowed and ignored.
                if keyword == "v" {
                    positions.push(Vec3::from(xyz));
                } else {
                    normals.push(Vec3::from(xyz));
                }
            }
            "f" => {
                polygon.clear();
                for word in words {
                    polygon.push(corner(word, positions.len(), normals.len()).map_err(|p| fail(format!("`{word}`: {p}")))?);
                }
                if polygon.len() < 3 {
                    return Err(fail(format!("a face needs 3 corners, this one has {}", polygon.len())));
                }
                for i in 1..polygon.len() - 1 {
                    corners.extend([polygon[0], polygon[i], polygon[i + 1]]);
                }
            }
            "vt" | "vp" | "o" | "g" | "s" | "usemtl" | "mtllib" | "l" | "p" => {}
            other => return Err(fail(format!("unknown statement `{other}`"))),
        }
    }
    if corners.is_empty() {
        return Err(LoadError::new(path, "the file has no faces"));
    }
    if corners.len() / 3 > u32::MAX as usize / 3 {
        return Err(LoadError::new(path, "too many triangles"));
    }
    let smooth = smooth_normals(&positions, &corners);
    let mut mesh = Mesh {
        name: path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
        positions: Vec::new(),
        normals: Vec::new(),
        indices: Vec::with_capacity(corners.len()),
        albedo: Vec3::splat(0.5),
    };
    let mut vertex_of: HashMap<(u32, u32), u32> = HashMap::new();
    for &(p, n) in &corners {
        let index = *vertex_of.entry((p, n)).or_insert_with(|| {
            let normal = if n == u32::MAX { smooth[p as usize] } else { normals[n as usize] };
            let normal = normal.try_normalize().unwrap_or(smooth[p as usize]);
            mesh.positions.push(positions[p as usize]);
            mesh.normals.push(normal);
            (mesh.positions.len() - 1) as u32
        });
        mesh.indices.push(index);
    }
    Ok(mesh)
}

/// One face corner `v[/t[/n]]` as (position, normal) indices, 0-based and checked.
fn corner(word: &str, positions: usize, normals: usize) -> Result<(u32, u32), String> {
    let mut parts = word.split('/');
    let position = resolve(parts.next().unwrap_or(""), positions, "position")?;
    let _texture = parts.next();
    let normal = match parts.next() {
        Some(n) if !n.is_empty() => resolve(n, normals, "normal")?,
        _ => u32::MAX,
    };
    if parts.next().is_some() {
        return Err("a corner has at most 3 parts".into());
    }
    Ok((position, normal))
}

fn resolve(word: &str, count: usize, what: &str) -> Result<u32, String> {
    let i: i64 = word.parse().map_err(|_| format!("`{word}` is not a {what} index"))?;
    let index = if i > 0 { i - 1 } else { count as i64 + i };
    if i == 0 || index < 0 || index >= count as i64 {
        return Err(format!("{what} {i} does not exist ({count} so far)"));
    }
    Ok(index as u32)
}

/// Per-position normals: the sum of the adjacent triangles' area-weighted normals; a
/// position no (non-degenerate) triangle touches points up.
fn smooth_normals(positions: &[Vec3], corners: &[(u32, u32)]) -> Vec<Vec3> {
    let mut sums = vec![Vec3::ZERO; positions.len()];
    for t in corners.chunks_exact(3) {
        let [a, b, c] = [t[0].0, t[1].0, t[2].0].map(|i| positions[i as usize]);
        let n = (b - a).cross(c - a);
        for corner in t {
            sums[corner.0 as usize] += n;
        }
    }
    sums.into_iter().map(|n| n.try_normalize().unwrap_or(Vec3::Y)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Mesh, LoadError> {
        read(Path::new("t.obj"), text.as_bytes())
    }

    #[test]
    fn quad_with_normals_and_negative_indices() {
        let mesh = parse("# a quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 2\nvt 0 0\nf -4//1 -3//1 -2//1 -1//1\n").unwrap();
        assert_eq!(mesh.triangles(), 2);
        assert_eq!(mesh.positions.len(), 4);
        assert_eq!(mesh.indices, vec![0, 1, 2, 0, 2, 3]);
        assert!(mesh.normals.iter().all(|n| (*n - Vec3::Z).length() < 1e-6), "normals are normalized");
        assert_eq!(mesh.validate(), Ok(()));
    }

    #[test]
    fn smooth_normals_when_the_file_has_none() {
        // A tetrahedron's corner normals point away from its centre.
        let mesh = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n").unwrap();
        let centre = mesh.positions.iter().sum::<Vec3>() / 4.0;
        for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
            assert!(n.dot(*p - centre) > 0.0, "{n} at {p}");
        }
        // v/t/n corners split a position that has two normals.
        let split = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 -1\nvt 0 0\nf 1/1/1 2/1/1 3/1/1\nf 1/1/2 3/1/2 2/1/2\n").unwrap();
        assert_eq!(split.positions.len(), 6);
    }

    #[test]
    fn errors_name_the_file_and_line() {
        for (text, needle) in [
            ("v 0 0\nf 1 1 1\n", "line 1: `v` needs 3 numbers"),
            ("v 0 0 0\nv 1 0 0\nf 1 2\n", "line 3: a face needs 3 corners"),
            ("v 0 0 0\nf 1 2 3\n", "position 2 does not exist"),
            ("v 0 0 0\nf 0 1 1\n", "position 0 does not exist"),
            ("v 0 0 nan\n", "not a finite number"),
            ("v 0 1e38 0\n", "`1e38` is beyond the limit of ±1e15"),
            ("v 0 0 0\n", "no faces"),
            ("bogus 1\n", "unknown statement `bogus`"),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1//9 2 3\n", "normal 9 does not exist"),
        ] {
            let e = parse(text).unwrap_err().to_string();
            assert!(e.starts_with("t.obj: ") && e.contains(needle) && !e.contains('\n'), "{text:?}: {e}");
        }
        let e = read(Path::new("t.obj"), &[0xff, 0xfe]).unwrap_err().to_string();
        assert!(e.contains("not UTF-8"), "{e}");
    }

    #[test]
    fn fuzz_obj_reader() {
        // Deterministic mutations of a small valid file: never a panic, errors are one line
        // naming the file, and what loads is a valid mesh.
        let seed = b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nvt 0 0\nf 1/1/1 2/1/1 3/1/1 4/1/1\nf -1 -2 -3\n";
        let alphabet = b"vnft/ -0123456789.\n#e";
        let mut state = 0x0b1_5eedu64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let (mut ok, mut failed) = (0, 0);
        for _ in 0..20_000 {
            let mut bytes = seed.to_vec();
            for _ in 0..1 + next() % 4 {
                let at = (next() % bytes.len() as u64) as usize;
                match next() % 3 {
                    0 => bytes[at] = alphabet[(next() % alphabet.len() as u64) as usize],
                    1 => bytes.insert(at, alphabet[(next() % alphabet.len() as u64) as usize]),
                    _ => bytes.truncate(at.max(1)),
                }
            }
            match std::panic::catch_unwind(|| read(Path::new("fuzz.obj"), &bytes)) {
                Err(_) => panic!("panicked on {:?}", String::from_utf8_lossy(&bytes)),
                Ok(Ok(mesh)) => {
                    assert_eq!(mesh.validate(), Ok(()), "{:?}", String::from_utf8_lossy(&bytes));
                    ok += 1;
                }
                Ok(Err(e)) => {
                    let text = e.to_string();
                    assert!(text.starts_with("fuzz.obj: ") && !text.contains('\n'), "{text}");
                    failed += 1;
                }
            }
        }
        assert!(ok > 0 && failed > 0, "{ok} parsed, {failed} rejected");
    }
}
