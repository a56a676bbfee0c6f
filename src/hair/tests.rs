//! Cross-format tests: the shared TressFX assets, round trips through `.hair`, `load`'s
//! dispatch, and a deterministic in-process fuzz of every parser.

use super::rng::Rng;
use super::*;
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// The shared assets live beside the repository; tests that need them skip (with a message)
/// where they are missing, so the crate still tests cleanly on its own.
fn assets() -> Option<PathBuf> {
    let dir = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/assets/tressfx"
    ));
    if dir.is_dir() {
        Some(dir)
    } else {
        eprintln!("skipping: {} not found", dir.display());
        None
    }
}

fn load_asset(dir: &Path, relative: &str) -> (HairStyle, LoadReport) {
    let path = dir.join(relative);
    load(path.to_str().unwrap()).unwrap_or_else(|e| panic!("{e}"))
}

/// A scratch folder unique to this test process and `name`.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("vkhr-hair-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Every shared `.tfx`, with the shape its README gives.
const TFX_ASSETS: &[(&str, usize, u32)] = &[
    ("ponytail/front_top.tfx", 876, 16),
    ("ponytail/side.tfx", 3_066, 16),
    ("ponytail/back.tfx", 517, 16),
    ("ponytail/tail.tfx", 474, 16),
    ("bear/bear.tfx", 48_113, 4),
    ("testhair1/TestHair1.tfx", 10_027, 4),
    ("ratboy/Ratboy_mohawk.tfx", 2_228, 32),
];

#[test]
fn shared_tfx_files_load_with_their_documented_shape() {
    let Some(dir) = assets() else { return };
    for &(file, strands, vertices) in TFX_ASSETS {
        let (style, report) = load_asset(&dir, file);
        assert_eq!(style.strands(), strands, "{file}");
        assert!(
            style.strand_segments.iter().all(|&s| s == vertices - 1),
            "{file}"
        );
        assert_eq!(report.dropped_strands, 0, "{file}");
        assert!(validate(&style).is_ok());
    }
}

#[test]
fn ponytail_project_grows_four_followers_per_guide() {
    let Some(dir) = assets() else { return };
    let (style, report) = load_asset(&dir, "ponytail/ponytail.tfxproj");
    assert_eq!(style.strands(), 24_665);
    assert_eq!(style.segments(), 369_975);
    assert_eq!(style.name, "ponytail");
    assert_eq!(style.shading.color, Some(Vec3::new(0.647, 0.420, 0.275)));
    assert_eq!(style.default_color, Vec3::new(0.647, 0.420, 0.275));
    assert_eq!(style.shading.specular_exponent, Some(80.0));
    assert!(
        report
            .notes
            .iter()
            .any(|n| n == "4,933 guide + 19,732 follow strands from 4 sections"),
        "{:?}",
        report.notes
    );
    // Guides first: the first 876 strands are front_top.tfx exactly.
    let (front, _) = load_asset(&dir, "ponytail/front_top.tfx");
    assert_eq!(&style.points[..front.points.len()], &front.points[..]);
    // Loading twice gives the same strands.
    assert_eq!(load_asset(&dir, "ponytail/ponytail.tfxproj").0, style);
}

#[test]
fn bear_project_grows_four_followers_per_guide() {
    let Some(dir) = assets() else { return };
    let (style, _) = load_asset(&dir, "bear/bear.tfxproj");
    assert_eq!(style.strands(), 48_113 * 5);
    assert_eq!(style.segments(), 48_113 * 5 * 3);
    assert_eq!(style.shading, ShadingHints::default()); // the bear has no hairColor or Ex1
}

#[test]
fn shared_tfx_survive_a_hair_round_trip_bit_exactly() {
    let Some(dir) = assets() else { return };
    for &(file, _, _) in TFX_ASSETS {
        let (style, _) = load_asset(&dir, file);
        let bytes = yuksel::write(&style).unwrap();
        let (back, _) = yuksel::read(Path::new("x.hair"), &bytes).unwrap();
        let bits = |s: &HairStyle| {
            s.points
                .iter()
                .map(|p| p.to_array().map(f32::to_bits))
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(&back), bits(&style), "{file}");
        assert_eq!(back.strand_segments, style.strand_segments);
    }
}

#[test]
fn builtin_styles_survive_a_hair_round_trip() {
    for name in builtin_names() {
        let style = procedural::generate(name).unwrap();
        let bytes = yuksel::write(&style).unwrap();
        let (mut back, _) = yuksel::read(Path::new("x.hair"), &bytes).unwrap();
        back.name = style.name.clone(); // the reader names a style after its file
        assert_eq!(back, style, "{name}");
    }
}

#[test]
fn write_file_then_load() {
    let dir = scratch("write");
    let style = procedural::generate("fur").unwrap();
    let path = dir.join("Fur.HAIR"); // the extension is matched case-insensitively
    yuksel::write_file(&style, &path).unwrap();
    let (back, _) = load(path.to_str().unwrap()).unwrap();
    assert_eq!(
        back,
        HairStyle {
            name: "Fur".into(),
            ..style
        }
    );
    let err = yuksel::write_file(&back, &dir.join("no/such/dir.hair")).unwrap_err();
    assert!(err.problem.starts_with("cannot write: "), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn load_dispatch_and_its_errors() {
    let (style, report) = load("builtin:curly").unwrap();
    assert_eq!(style.name, "builtin:curly");
    assert_eq!(report.notes.len(), 1);
    let err = load("builtin:bald").unwrap_err();
    assert_eq!(
        err.to_string(),
        "builtin:bald: unknown built-in style (valid: straight, curly, fur)"
    );
    let err = load("hair.obj").unwrap_err();
    assert_eq!(
        err.to_string(),
        "hair.obj: unknown format (expected .hair, .tfx, .tfxproj or builtin:NAME)"
    );
    assert!(load("noextension").is_err());
    for missing in [
        "/no/such/file.hair",
        "/no/such/file.TFX",
        "/no/such/file.tfxProj",
    ] {
        let err = load(missing).unwrap_err();
        assert_eq!(err.path, missing);
        assert!(
            err.problem.starts_with("cannot read: ") && err.problem.contains("No such file"),
            "{err}"
        );
    }
}

#[test]
fn tfx_extension_is_case_insensitive() {
    let dir = scratch("case");
    let path = dir.join("Small.TfX");
    std::fs::write(&path, tfx::tests::v3(2, 2)).unwrap();
    let (style, _) = load(path.to_str().unwrap()).unwrap();
    assert_eq!(style.strands(), 2);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn validate_checks_each_invariant() {
    let good = procedural::generate("straight").unwrap();
    assert_eq!(validate(&good), Ok(()));
    let broken = |f: fn(&mut HairStyle)| {
        let mut s = good.clone();
        f(&mut s);
        validate(&s).unwrap_err()
    };
    assert_eq!(broken(|s| s.strand_segments.clear()), "no strands");
    assert!(broken(|s| s.strand_segments[0] += 1)
        .contains("segment counts need 650,001 points but there are 650,000"));
    assert!(broken(|s| s.thickness = Some(vec![1.0])).starts_with("thickness array has 1 entries"));
    assert!(broken(|s| s.transparency = Some(vec![])).starts_with("transparency array"));
    assert!(broken(|s| s.colors = Some(vec![Vec3::ONE; 3])).starts_with("colors array"));
    assert_eq!(
        broken(|s| s.points[7].y = f32::INFINITY),
        "point 7 is not finite"
    );
}

#[test]
fn prepared_ponytail_is_consistent() {
    let Some(dir) = assets() else { return };
    let (style, _) = load_asset(&dir, "ponytail/ponytail.tfxproj");
    let p = prepare::prepare(&style);
    assert_eq!(p.positions.len(), style.points.len());
    assert_eq!(p.indices.len(), 2 * 369_975);
    assert!(p.indices.iter().all(|&i| (i as usize) < style.points.len()));
    for t in &p.tangents {
        assert!((Vec3::new(t[0], t[1], t[2]).length() - 1.0).abs() < 1e-4);
    }
    let tips = p.positions.iter().filter(|q| q[3] == 0.0).count();
    assert_eq!(tips, style.strands());
    // The reference's 28 B per vertex + 8 B per segment, plus our 4 B tangent w and 4 B colour.
    assert_eq!(p.gpu_bytes(), style.points.len() * 36 + 369_975 * 8);
    assert!(p.radius > 1.0 && p.bounds_min.min_element() > f32::MIN);
}

// ---- deterministic in-process fuzzing -------------------------------------------------

/// Upper bound on wall time for each fuzz test, so a slow machine still finishes promptly.
const FUZZ_BUDGET: Duration = Duration::from_secs(2);
const FUZZ_ITERATIONS: usize = 20_000;

/// Fields worth corrupting: zero, one, extremes, and values chosen to overflow products.
const HOSTILE_U32: &[u32] = &[
    0,
    1,
    2,
    0xFFFF,
    0x1_0000,
    0x1555_5556,
    0x4000_0000,
    0x8000_0000,
    u32::MAX,
];

fn mutate(rng: &mut Rng, seed: &[u8], header_fields: &[usize]) -> Vec<u8> {
    let mut bytes = seed.to_vec();
    let pick = |rng: &mut Rng, n: usize| (rng.next_u64() % n as u64) as usize;
    for _ in 0..1 + pick(rng, 3) {
        match pick(rng, 4) {
            0 if !bytes.is_empty() => {
                for _ in 0..1 + pick(rng, 8) {
                    let at = pick(rng, bytes.len());
                    bytes[at] = rng.next_u64() as u8;
                }
            }
            1 => bytes.truncate(pick(rng, bytes.len() + 1)),
            2 | 3 => {
                let at = header_fields[pick(rng, header_fields.len())];
                let value = if rng.next_f32() < 0.7 {
                    HOSTILE_U32[pick(rng, HOSTILE_U32.len())]
                } else {
                    rng.next_u64() as u32
                };
                if at + 4 <= bytes.len() {
                    bytes[at..at + 4].copy_from_slice(&value.to_le_bytes());
                }
            }
            _ => {}
        }
    }
    bytes
}

/// Parses every mutated input, asserting "never panic, errors are one line naming the file,
/// successes uphold the invariants".
fn fuzz(
    name: &str,
    seeds: &[Vec<u8>],
    fields: &[usize],
    parse: impl Fn(&Path, &[u8]) -> Result<(HairStyle, LoadReport), LoadError>,
) {
    let path = Path::new(name);
    let mut rng = Rng::new(0xF022_0000 ^ name.len() as u64);
    let start = Instant::now();
    let (mut ok, mut failed) = (0, 0);
    for i in 0..FUZZ_ITERATIONS {
        if start.elapsed() > FUZZ_BUDGET {
            break;
        }
        let seed = &seeds[i % seeds.len()];
        let input = mutate(&mut rng, seed, fields);
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| parse(path, &input)));
        match result {
            Err(_) => panic!("{name}: parser panicked on input {input:02x?}"),
            Ok(Ok((style, _))) => {
                assert_eq!(validate(&style), Ok(()), "{name}: {input:02x?}");
                ok += 1;
            }
            Ok(Err(e)) => {
                let text = e.to_string();
                assert!(
                    !text.contains('\n') && !text.contains('\r'),
                    "multi-line error: {text:?}"
                );
                assert!(text.starts_with(&format!("{name}: ")), "{text}");
                failed += 1;
            }
        }
    }
    eprintln!(
        "{name}: {ok} parsed, {failed} rejected in {:?}",
        start.elapsed()
    );
    // Both outcomes must occur, or the mutations are not exercising the parser.
    assert!(
        ok > 0 && failed > 0,
        "{name}: {ok} parsed, {failed} rejected"
    );
}

#[test]
fn fuzz_hair_reader() {
    let mut seeds = Vec::new();
    for (mixed, optional) in [(false, false), (true, false), (true, true)] {
        seeds.push(yuksel::write(&small_style(mixed, optional)).unwrap());
    }
    // One with the reference's extension flags (tangents, indices, bbox) and their arrays.
    let mut ext = seeds[0].clone();
    ext[12..16].copy_from_slice(&(2u32 | 32 | 64 | 128).to_le_bytes());
    ext.resize(ext.len() + 6 * 12 + 4 * 8, 0);
    seeds.push(ext);
    fuzz(
        "fuzz.hair",
        &seeds,
        &[4, 8, 12, 16, 20, 24, 128],
        yuksel::read,
    );
}

#[test]
fn fuzz_tfx_reader() {
    let seeds = vec![
        tfx::tests::v3(3, 4),
        tfx::tests::v3(1, 2),
        tfx::tests::v4(3, 4),
        tfx::tests::v4(2, 2),
    ];
    fuzz(
        "fuzz.tfx",
        &seeds,
        &[0, 4, 8, 12, 16, 20, 24, 28],
        tfx::read,
    );
}

#[test]
fn fuzz_tfxproj_reader() {
    // A real folder with one small .tfx, so some random projects load and grow strands.
    let dir = scratch("fuzz-proj");
    std::fs::write(dir.join("x.tfx"), tfx::tests::v3(2, 3)).unwrap();
    let path = dir.join("fuzz.tfxproj");
    let words = [
        "#",
        "# x.tfx 4 1 1",
        "x.tfx",
        "X.TFX",
        "missing.tfx",
        "../x.tfx",
        "hairColor",
        "Ex1",
        "Ks1",
        "version",
        "3.0",
        "0",
        "1",
        "4",
        "-1",
        "0.4",
        "5.0",
        "NaN",
        "inf",
        "-inf",
        "1e40",
        "99999999999",
        "4294967295",
        "sim.tfxsim",
        "é",
        "\u{0}",
        "\u{1b}[31m",
        "\t",
        "\u{2028}",
        "",
    ];
    let mut rng = Rng::new(0x7F9_F022);
    let start = Instant::now();
    let (mut ok, mut failed) = (0, 0);
    for _ in 0..FUZZ_ITERATIONS / 4 {
        if start.elapsed() > FUZZ_BUDGET {
            break;
        }
        let mut text = String::new();
        for _ in 0..rng.next_u64() % 8 {
            if rng.next_f32() < 0.3 {
                // A well-formed section line, so that whole projects load now and then.
                let pick = |rng: &mut Rng, options: &[&'static str]| {
                    options[(rng.next_u64() % options.len() as u64) as usize]
                };
                let follow = pick(&mut rng, &["0", "1", "4"]);
                let radius = pick(&mut rng, &["0", "0.4", "3e30"]);
                let tip = pick(&mut rng, &["0", "5.0", "-2", "3e38"]);
                text.push_str(&format!("x.tfx {follow} {radius} {tip} x.tfxsim\n"));
                continue;
            }
            for _ in 0..rng.next_u64() % 8 {
                text.push_str(words[(rng.next_u64() % words.len() as u64) as usize]);
                text.push(if rng.next_f32() < 0.9 { ' ' } else { '\r' });
            }
            text.push('\n');
        }
        if rng.next_f32() < 0.1 {
            // Raw bytes too, decoded as the loader decodes them.
            let raw: Vec<u8> = (0..rng.next_u64() % 64)
                .map(|_| rng.next_u64() as u8)
                .collect();
            text.push_str(&String::from_utf8_lossy(&raw));
        }
        match std::panic::catch_unwind(|| tfxproj::read(&path, &text)) {
            Err(_) => panic!("tfxproj parser panicked on {text:?}"),
            Ok(Ok((style, _))) => {
                assert_eq!(validate(&style), Ok(()));
                ok += 1;
            }
            Ok(Err(e)) => {
                let msg = e.to_string();
                assert!(
                    !msg.contains('\n') && !msg.contains('\r'),
                    "multi-line error: {msg:?}"
                );
                failed += 1;
            }
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
    eprintln!(
        "fuzz.tfxproj: {ok} parsed, {failed} rejected in {:?}",
        start.elapsed()
    );
    assert!(ok > 0 && failed > 0, "{ok} parsed, {failed} rejected");
}

/// Two or three short strands, with or without mixed segment counts and optional arrays.
fn small_style(mixed: bool, optional: bool) -> HairStyle {
    let strand_segments = if mixed { vec![1, 3] } else { vec![2, 2] };
    let n: usize = strand_segments.iter().map(|&s| s as usize + 1).sum();
    HairStyle {
        name: "s".into(),
        strand_segments,
        points: (0..n).map(|i| Vec3::new(i as f32, 1.0, 2.0)).collect(),
        thickness: optional.then(|| vec![0.1; n]),
        transparency: optional.then(|| vec![0.5; n]),
        colors: optional.then(|| vec![Vec3::ONE; n]),
        default_thickness: DEFAULT_THICKNESS,
        default_transparency: 0.0,
        default_color: DEFAULT_COLOR,
        info: "fuzz seed".into(),
        shading: ShadingHints::default(),
    }
}
