//! `vkhr bench --preset quick` end to end: every scenario measured, the accuracy scenarios
//! compared with the reference (FLIP in [0, 1], the reference's noise recorded), the charts
//! and the index written, and a second run served from the reference cache.

use std::process::Command;

fn bench(out: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_vkhr"))
        .args(["bench", "--preset", "quick", "--validate", "--out"])
        .arg(out)
        .output()
        .expect("run vkhr bench")
}

fn column<'a>(header: &[&str], row: &[&'a str], name: &str) -> &'a str {
    let i = header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name:?} in {header:?}"));
    row[i]
}

/// Splits a CSV line, keeping quoted fields (the device name has commas) whole.
fn fields(line: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let (mut start, mut quoted) = (0, false);
    for (i, c) in line.char_indices() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => {
                out.push(line[start..i].trim_matches('"'));
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(line[start..].trim_matches('"'));
    out
}

#[test]
fn the_quick_preset_measures_speed_and_accuracy_and_caches_its_references() {
    let out = std::env::temp_dir().join(format!("vkhr-bench-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let first = bench(&out);
    assert!(first.status.success(), "vkhr bench failed: {}", String::from_utf8_lossy(&first.stderr));
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let mut lines = csv.lines();
    let header = fields(lines.next().unwrap());
    let rows: Vec<Vec<&str>> = lines.map(fields).collect();
    assert!(rows.len() >= 10, "only {} scenarios", rows.len());
    let mut compared = 0;
    for row in &rows {
        assert_eq!(row.len(), header.len(), "a row with {} fields under {} columns", row.len(), header.len());
        let frame_ms: f64 = column(&header, row, "Total Frame Time").parse().unwrap();
        assert!(frame_ms > 0.0, "{row:?}");
        let image = out.join("images").join(column(&header, row, "Screenshot"));
        assert!(image.is_file(), "{} missing", image.display());
        let flip = column(&header, row, "FLIP");
        if !flip.is_empty() {
            let (flip, hair): (f64, f64) = (flip.parse().unwrap(), column(&header, row, "FLIP (hair)").parse().unwrap());
            assert!((0.0..=1.0).contains(&flip) && (0.0..=1.0).contains(&hair), "{row:?}");
            // The error is concentrated in the hair: the background matches exactly.
            assert!(hair >= flip, "{row:?}");
            let noise: f64 = column(&header, row, "Reference Noise").parse().unwrap();
            assert!(noise > 0.0 && noise < flip.max(0.2), "{row:?}");
            compared += 1;
        }
    }
    assert!(compared >= 6, "only {compared} scenarios compared with the reference");
    // The strand sweep draws fewer strands for lower ratios.
    let strands: Vec<u64> = rows.iter().filter(|r| column(&header, r, "Family") == "strands").map(|r| column(&header, r, "Strands").parse().unwrap()).collect();
    assert!(strands.len() == 3 && strands[0] > strands[1] && strands[1] > strands[2], "{strands:?}");
    for chart in ["time-vs-coverage", "time-vs-strands", "time-vs-steps"] {
        let found = std::fs::read_dir(&out).unwrap().filter_map(|e| e.ok()).any(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.starts_with(chart) && name.ends_with(".png")
        });
        assert!(found, "no {chart} chart");
    }
    let index = std::fs::read_to_string(out.join("index.html")).unwrap();
    assert!(index.contains("error-vs-time") && index.contains("results.csv"));

    // A second run renders no reference: the cache holds them all (same files, same FLIP).
    let cached: Vec<_> = std::fs::read_dir(out.join("references")).unwrap().filter_map(|e| e.ok()).map(|e| e.path()).collect();
    let second = bench(&out);
    assert!(second.status.success());
    let again: Vec<_> = std::fs::read_dir(out.join("references")).unwrap().filter_map(|e| e.ok()).map(|e| e.path()).collect();
    assert_eq!(cached.len(), again.len());
    let csv2 = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let flips = |text: &str| -> Vec<String> {
        let mut l = text.lines();
        let h = fields(l.next().unwrap());
        l.map(|line| column(&h, &fields(line), "FLIP").to_string()).collect()
    };
    assert_eq!(flips(&csv), flips(&csv2), "the cached references gave other FLIP figures");
    let _ = std::fs::remove_dir_all(&out);
}
