//! GPU benchmarks: per-pass timestamps (one submission per pass, so the figures are right
//! on every driver), median over frames after warm-up, several methods in one run so that
//! their ratios are comparable. Used by `benches/`; charts are drawn by `chart` (plotters).

pub mod chart;
pub mod command;
pub mod figures;
pub mod measure;
pub mod references;
pub mod reread;
pub mod report;
pub mod scenarios;

use crate::gpu::GpuContext;
use crate::render::{ppll, Renderer, Submission};
use crate::settings::RenderSettings;
use anyhow::Result;
use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::sync::Arc;

/// One measured configuration.
#[derive(Clone, Debug)]
pub struct Case {
    pub label: String,
    pub input: String,
    pub settings: RenderSettings,
    /// Camera distance in bounding-sphere radii.
    pub distance: f32,
}

#[derive(Clone, Debug)]
pub struct Row {
    pub case: Case,
    pub device: String,
    pub width: u32,
    pub height: u32,
    pub strands: usize,
    pub segments: usize,
    pub frames: usize,
    /// Median GPU ms per pass, in execution order.
    pub passes: Vec<(&'static str, f64)>,
    pub frame_ms: f64,
    pub hair_pixels: u64,
    pub ppll_fragments: u64,
    pub ppll_bytes: u64,
    pub reference_ppll_bytes: u64,
    pub memory_total: u64,
}

/// View size from `VKHR_BENCH_SIZE=WxH`, else 1280x720.
pub fn size_from_env() -> (u32, u32) {
    std::env::var("VKHR_BENCH_SIZE")
        .ok()
        .and_then(|s| s.split_once('x').and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?))))
        .unwrap_or((1280, 720))
}

/// Measured frames from `VKHR_BENCH_FRAMES`, else `default`.
pub fn frames_from_env(default: usize) -> usize {
    std::env::var("VKHR_BENCH_FRAMES").ok().and_then(|s| s.parse().ok()).unwrap_or(default)
}

pub fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(|a, b| a.total_cmp(b));
    let mid = values.len() / 2;
    if values.len() % 2 == 1 { values[mid] } else { 0.5 * (values[mid - 1] + values[mid]) }
}

/// Render each case `warmup + frames` times and keep the medians of the last `frames`.
pub fn run(ctx: &Arc<GpuContext>, cases: &[Case], width: u32, height: u32, warmup: usize, frames: usize) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    // Loaded and prepared as `vkhr INPUT` does (shuffled into the level of detail's order,
    // centred): the order decides which strands a subset holds and how its atomics collide.
    let mut loaded: Option<(String, crate::render::SceneContent)> = None;
    for case in cases {
        if loaded.as_ref().map(|(input, _)| input != &case.input).unwrap_or(true) {
            loaded = Some((case.input.clone(), crate::input::load_input(&case.input)?.prepare()));
        }
        let (_, content) = loaded.as_ref().unwrap();
        let camera = measure::camera(content, &case.settings, case.distance, width, height);
        let mut renderer = Renderer::for_scene(ctx.clone(), &content.refs(), &content.meshes, &case.settings, &camera, width, height)?;
        let mut per_pass: Vec<(&'static str, Vec<f64>)> = Vec::new();
        let mut totals = Vec::new();
        let mut last = None;
        for i in 0..warmup + frames {
            let out = renderer.render(&case.settings, &camera, Submission::PerPass, false)?;
            if i >= warmup {
                for (name, ms) in &out.passes {
                    match per_pass.iter_mut().find(|(n, _)| n == name) {
                        Some((_, v)) => v.push(*ms),
                        None => per_pass.push((name, vec![*ms])),
                    }
                }
                totals.push(out.frame_ms);
            }
            last = Some(out);
        }
        let last = last.expect("at least one frame");
        eprintln!("  {}: {:.1} ms per frame", case.label, median(&mut totals.clone()));
        let memory = renderer.memory();
        let ppll_bytes = memory.iter().filter(|(n, _)| n.starts_with("ppll")).map(|(_, b)| b).sum();
        rows.push(Row {
            case: case.clone(),
            device: ctx.device_name.clone(),
            width,
            height,
            strands: content.styles.iter().map(|s| s.hair.strands).sum(),
            segments: content.styles.iter().map(|s| s.hair.segments).sum(),
            frames,
            passes: per_pass.into_iter().map(|(n, mut v)| (n, median(&mut v))).collect(),
            frame_ms: median(&mut totals),
            hair_pixels: last.hair_pixels,
            ppll_fragments: last.ppll.map_or(0, |p| p.fragments),
            ppll_bytes,
            reference_ppll_bytes: ppll::reference_bytes(width, height),
            memory_total: memory.iter().map(|(_, b)| b).sum(),
        });
    }
    Ok(rows)
}

fn pass_names(rows: &[Row]) -> Vec<&'static str> {
    let mut seen = BTreeSet::new();
    let mut names = Vec::new();
    for row in rows {
        for (name, _) in &row.passes {
            if seen.insert(*name) {
                names.push(*name);
            }
        }
    }
    names
}

fn pass_ms(row: &Row, name: &str) -> f64 {
    row.passes.iter().find(|(n, _)| *n == name).map_or(0.0, |(_, ms)| *ms)
}

/// Comma-separated, one row per case, every pass a column (0 when it did not run).
pub fn csv(rows: &[Row]) -> String {
    let names = pass_names(rows);
    let mut out = String::from(
        "label,input,renderer,device,width,height,distance_radii,strands,segments,frames,hair_pixels,\
         ppll_fragments,ppll_bytes,reference_ppll_bytes,memory_total,frame_ms",
    );
    for name in &names {
        let _ = write!(out, ",{name}_ms");
    }
    out.push('\n');
    for r in rows {
        let renderer = crate::settings::SettingValue::show_setting(&r.case.settings.renderer);
        let _ = write!(
            out,
            "{},{},{renderer},{},{},{},{},{},{},{},{},{},{},{},{},{:.3}",
            report::quote(&r.case.label),
            report::quote(&r.case.input),
            report::quote(&r.device),
            r.width,
            r.height,
            r.case.distance,
            r.strands,
            r.segments,
            r.frames,
            r.hair_pixels,
            r.ppll_fragments,
            r.ppll_bytes,
            r.reference_ppll_bytes,
            r.memory_total,
            r.frame_ms
        );
        for name in &names {
            let _ = write!(out, ",{:.3}", pass_ms(r, name));
        }
        out.push('\n');
    }
    out
}

/// A fixed-width table for the terminal.
pub fn table(rows: &[Row]) -> String {
    let names = pass_names(rows);
    let mut out = format!("{:<28} {:>6} {:>9} {:>10} {:>10}", "case", "dist", "frame ms", "PPLL MB", "ref. MB");
    for name in &names {
        let _ = write!(out, " {:>12}", name);
    }
    out.push('\n');
    for r in rows {
        let _ = write!(
            out,
            "{:<28} {:>6.1} {:>9.2} {:>10.1} {:>10.1}",
            r.case.label,
            r.case.distance,
            r.frame_ms,
            r.ppll_bytes as f64 / 1e6,
            r.reference_ppll_bytes as f64 / 1e6
        );
        for name in &names {
            let _ = write!(out, " {:>12.2}", pass_ms(r, name));
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quotes_the_fields_that_hold_commas() {
        let case = Case { label: "bear far moving, all".into(), input: "a,b.hair".into(), settings: RenderSettings::default(), distance: 8.0 };
        let row = Row {
            case,
            device: "llvmpipe (LLVM 15.0.6, 256 bits)".into(),
            width: 64,
            height: 32,
            strands: 1,
            segments: 2,
            frames: 3,
            passes: vec![("voxelize", 1.5)],
            frame_ms: 4.0,
            hair_pixels: 5,
            ppll_fragments: 6,
            ppll_bytes: 7,
            reference_ppll_bytes: 8,
            memory_total: 9,
        };
        let text = csv(&[row]);
        let mut lines = text.lines();
        let header = lines.next().unwrap().split(',').count();
        let fields = reread::fields(lines.next().unwrap());
        assert_eq!(fields.len(), header, "{text}");
        assert_eq!(fields[..4], ["bear far moving, all", "a,b.hair", "raster", "llvmpipe (LLVM 15.0.6, 256 bits)"]);
        assert_eq!(fields[fields.len() - 1], "1.500");
    }

    #[test]
    fn medians() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), 2.5);
    }
}
