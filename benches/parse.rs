//! Hair loading benchmarks: parse throughput (MB/s) of `.hair` and `.tfx`, and the time to
//! grow TressFX follow strands and the built-in styles, and to prepare a style for the GPU. Run with `cargo bench --bench parse`.
//!
//! Prints a table and writes `bench-parse.csv` to `$CARGO_TARGET_DIR` (or `./target`).
//! Rows that need the shared TressFX assets (`../shared/assets/tressfx`, or
//! `$VKHR_ASSETS`) are skipped with a message when those are missing.

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};
use vkhr::hair::{prepare, procedural, tfx, tfxproj, yuksel, HairStyle};

/// Each case repeats until it has this many samples and has run at least `MIN_TIME`.
const MIN_SAMPLES: usize = 7;
const MIN_TIME: Duration = Duration::from_millis(300);
const MAX_SAMPLES: usize = 200;

struct Row {
    case: String,
    unit: &'static str,
    median: f64,
    samples: usize,
    detail: String,
}

fn main() {
    let mut rows = Vec::new();
    let assets = assets_dir();

    for name in procedural::NAMES {
        rows.push(builtin_generation(name));
    }
    let straight = procedural::generate("straight").expect("built-in style");
    rows.push(hair_throughput("builtin:straight → .hair", &straight));
    rows.push(preparation(
        "builtin:fur",
        &procedural::generate("fur").expect("built-in style"),
    ));

    match &assets {
        Some(dir) => asset_rows(dir, &mut rows),
        None => println!(
            "skipping the TressFX rows: no assets at ../shared/assets/tressfx (set VKHR_ASSETS)"
        ),
    }

    print_table(&rows);
    write_csv(&rows);
}

fn assets_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("VKHR_ASSETS")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("../shared/assets/tressfx"));
    dir.is_dir().then_some(dir)
}

fn asset_rows(dir: &Path, rows: &mut Vec<Row>) {
    for file in ["bear/bear.tfx", "ponytail/side.tfx"] {
        match std::fs::read(dir.join(file)) {
            Ok(bytes) => rows.push(tfx_throughput(file, &bytes)),
            Err(e) => println!("skipping {file}: {e}"),
        }
    }
    for project in ["ponytail/ponytail.tfxproj", "bear/bear.tfxproj"] {
        match follow_generation(dir, project) {
            Ok(row) => rows.push(row),
            Err(e) => println!("skipping {project}: {e}"),
        }
    }
    if let Ok((ponytail, _)) =
        vkhr::hair::load(dir.join("ponytail/ponytail.tfxproj").to_str().unwrap_or(""))
    {
        rows.push(hair_throughput("ponytail.tfxproj → .hair", &ponytail));
    }
}

/// Runs `f` repeatedly and returns the median seconds and the number of samples.
fn measure(mut f: impl FnMut()) -> (f64, usize) {
    f(); // warm caches and the allocator
    let start = Instant::now();
    let mut samples = Vec::new();
    while samples.len() < MIN_SAMPLES || (start.elapsed() < MIN_TIME && samples.len() < MAX_SAMPLES)
    {
        let t = Instant::now();
        f();
        samples.push(t.elapsed().as_secs_f64());
    }
    samples.sort_by(f64::total_cmp);
    (samples[samples.len() / 2], samples.len())
}

fn throughput_row(case: String, bytes: usize, seconds: f64, samples: usize, detail: String) -> Row {
    Row {
        case,
        unit: "MB/s",
        median: bytes as f64 / 1e6 / seconds,
        samples,
        detail,
    }
}

fn hair_throughput(case: &str, style: &HairStyle) -> Row {
    let bytes = yuksel::write(style).expect("a valid style writes");
    let path = Path::new("bench.hair");
    let (seconds, samples) = measure(|| {
        black_box(yuksel::read(path, black_box(&bytes)).expect("parses"));
    });
    let detail = format!(
        "{} strands, {:.1} MB",
        style.strands(),
        bytes.len() as f64 / 1e6
    );
    throughput_row(
        format!("parse {case}"),
        bytes.len(),
        seconds,
        samples,
        detail,
    )
}

fn tfx_throughput(file: &str, bytes: &[u8]) -> Row {
    let path = Path::new(file);
    let (seconds, samples) = measure(|| {
        black_box(tfx::read(path, black_box(bytes)).expect("parses"));
    });
    let detail = format!("{:.1} MB", bytes.len() as f64 / 1e6);
    throughput_row(
        format!("parse {file}"),
        bytes.len(),
        seconds,
        samples,
        detail,
    )
}

fn builtin_generation(name: &str) -> Row {
    let mut strands = 0;
    let (seconds, samples) = measure(|| {
        strands = black_box(procedural::generate(name).expect("built-in style")).strands();
    });
    Row {
        case: format!("generate builtin:{name}"),
        unit: "ms",
        median: seconds * 1e3,
        samples,
        detail: format!("{strands} strands"),
    }
}

/// `prepare` (tangents, colours, indices, bounds) on a large style.
fn preparation(case: &str, style: &HairStyle) -> Row {
    let (seconds, samples) = measure(|| {
        black_box(prepare::prepare(black_box(style)));
    });
    Row {
        case: format!("prepare {case}"),
        unit: "ms",
        median: seconds * 1e3,
        samples,
        detail: format!("{} points", style.points.len()),
    }
}

/// Times only the follow-strand growth of every section (the guides are parsed up front).
fn follow_generation(dir: &Path, project: &str) -> Result<Row, String> {
    let path = dir.join(project);
    let text = std::fs::read_to_string(&path).map_err(|e| e.to_string())?;
    let parsed = tfxproj::parse(&text)?;
    let folder = path.parent().unwrap_or(Path::new("."));
    let mut sections = Vec::new();
    for section in &parsed.sections {
        let file = folder.join(&section.file);
        let bytes = std::fs::read(&file).map_err(|e| format!("{}: {e}", file.display()))?;
        let (guides, _) = tfx::read(&file, &bytes).map_err(|e| e.to_string())?;
        sections.push((guides, section.clone()));
    }
    let mut strands = 0;
    let (seconds, samples) = measure(|| {
        strands = 0;
        for (i, (guides, s)) in sections.iter().enumerate() {
            let seed = tfxproj::FOLLOW_SEED + i as u64;
            let grown = tfxproj::generate_follow_strands(
                guides,
                s.follow_per_guide,
                s.radius,
                s.tip_separation,
                seed,
            );
            strands += black_box(grown).strands();
        }
    });
    Ok(Row {
        case: format!("follow strands {project}"),
        unit: "ms",
        median: seconds * 1e3,
        samples,
        detail: format!("{strands} strands"),
    })
}

fn print_table(rows: &[Row]) {
    let width = rows.iter().map(|r| r.case.len()).max().unwrap_or(4);
    println!(
        "{:<width$}  {:>10}  {:<5} {:>7}  detail",
        "case", "median", "unit", "samples"
    );
    for r in rows {
        println!(
            "{:<width$}  {:>10.1}  {:<5} {:>7}  {}",
            r.case, r.median, r.unit, r.samples, r.detail
        );
    }
}

fn write_csv(rows: &[Row]) {
    let dir = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("target"));
    let mut csv = String::from("case,median,unit,samples,detail\n");
    for r in rows {
        csv.push_str(&format!(
            "\"{}\",{:.3},{},{},\"{}\"\n",
            r.case, r.median, r.unit, r.samples, r.detail
        ));
    }
    let path = dir.join("bench-parse.csv");
    match std::fs::create_dir_all(&dir).and_then(|_| std::fs::write(&path, csv)) {
        Ok(()) => println!("wrote {}", path.display()),
        Err(e) => println!("could not write {}: {e}", path.display()),
    }
}
