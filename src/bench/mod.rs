//! GPU benchmarks: per-pass timestamps (one submission per pass, so the figures are right
//! on every driver), median over frames after warm-up, several methods in one run so that
//! their ratios are comparable. Used by `benches/`; charts are drawn by `chart` (plotters).

pub mod chart;

use crate::gpu::GpuContext;
use crate::hair::{self, prepare::prepare};
use crate::render::camera::Camera;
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
    let mut loaded: Option<(String, hair::HairStyle, hair::PreparedHair)> = None;
    for case in cases {
        if loaded.as_ref().map(|(input, _, _)| input != &case.input).unwrap_or(true) {
            let (style, _) = hair::load(&case.input)?;
            let prepared = prepare(&style);
            loaded = Some((case.input.clone(), style, prepared));
        }
        let (_, style, prepared) = loaded.as_ref().unwrap();
        let (center, radius) = crate::render::framing_sphere(prepared, &case.settings);
        let camera = Camera::framing(center, radius, Some(case.distance), &case.settings, width as f32 / height as f32);
        let mut renderer = Renderer::new(ctx.clone(), prepared, &style.shading, &case.settings, &camera, width, height)?;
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
            strands: prepared.strands,
            segments: prepared.segments,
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
            "{},{},{renderer},\"{}\",{},{},{},{},{},{},{},{},{},{},{},{:.3}",
            r.case.label,
            r.case.input,
            r.device,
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

/// Mean absolute difference of two RGBA8 images, in 8-bit steps (RGB only).
pub fn image_error(a: &[u8], b: &[u8]) -> f64 {
    let (mut sum, mut n) = (0.0, 0usize);
    for (pa, pb) in a.chunks_exact(4).zip(b.chunks_exact(4)) {
        for c in 0..3 {
            sum += (pa[c] as f64 - pb[c] as f64).abs();
            n += 1;
        }
    }
    if n == 0 { 0.0 } else { sum / n as f64 }
}

/// One point of a speed-against-accuracy sweep.
#[derive(Clone, Debug)]
pub struct TradeoffPoint {
    pub sweep: String,
    pub value: String,
    pub frame_ms: f64,
    /// Mean absolute error against the sweep's reference image (8-bit steps).
    pub error: f64,
}

/// Render `input` with each settings variant (median GPU time after warm-up) and measure its
/// image error against `reference` (rendered the same way).
pub fn tradeoff(
    ctx: &Arc<GpuContext>,
    input: &str,
    distance: f32,
    width: u32,
    height: u32,
    frames: usize,
    sweep: &str,
    reference: &RenderSettings,
    variants: &[(String, RenderSettings)],
) -> Result<Vec<TradeoffPoint>> {
    let (style, _) = hair::load(input)?;
    let prepared = prepare(&style);
    let render = |settings: &RenderSettings| -> Result<(f64, Vec<u8>)> {
        let (center, radius) = crate::render::framing_sphere(&prepared, settings);
        let camera = Camera::framing(center, radius, Some(distance), settings, width as f32 / height as f32);
        let mut renderer = Renderer::new(ctx.clone(), &prepared, &style.shading, settings, &camera, width, height)?;
        let mut times = Vec::new();
        for _ in 0..1 + frames {
            times.push(renderer.render(settings, &camera, Submission::PerPass, false)?.frame_ms);
        }
        let image = renderer.render(settings, &camera, Submission::Single, true)?.pixels.unwrap_or_default();
        Ok((median(&mut times[1..].to_vec()), image))
    };
    let (_, truth) = render(reference)?;
    let mut points = Vec::new();
    for (value, settings) in variants {
        let (ms, image) = render(settings)?;
        let error = image_error(&image, &truth);
        eprintln!("  {sweep} = {value}: {ms:.1} ms, error {error:.3}");
        points.push(TradeoffPoint { sweep: sweep.into(), value: value.clone(), frame_ms: ms, error });
    }
    Ok(points)
}

pub fn tradeoff_csv(points: &[TradeoffPoint]) -> String {
    let mut out = String::from("sweep,value,frame_ms,error\n");
    for p in points {
        let _ = writeln!(out, "{},{},{:.3},{:.4}", p.sweep, p.value, p.frame_ms, p.error);
    }
    out
}

/// The speed-against-accuracy chart: GPU frame time (x, log) against image error (y), one
/// line per sweep, each point labelled with its value.
pub fn tradeoff_chart(points: &[TradeoffPoint], title: &str) -> chart::Chart {
    let mut series: Vec<chart::Series> = Vec::new();
    for p in points {
        let point = chart::Point { x: p.frame_ms, y: p.error, label: Some(p.value.clone()) };
        match series.iter_mut().find(|s| s.name == p.sweep) {
            Some(s) => s.points.push(point),
            None => series.push(chart::Series { name: p.sweep.clone(), points: vec![point], line: true }),
        }
    }
    chart::Chart {
        title: title.to_string(),
        x: chart::Axis { label: "GPU frame time (ms)".into(), log: true },
        y: chart::Axis { label: "mean abs. error (8-bit)".into(), log: false },
        series,
        front: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians_and_image_errors() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), 2.5);
        let a = [10u8, 20, 30, 255, 0, 0, 0, 255];
        let b = [13u8, 20, 27, 0, 0, 6, 0, 0];
        // |3| + |0| + |3| + |0| + |6| + |0| over 6 colour channels; alpha is ignored.
        assert!((image_error(&a, &b) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn the_chart_has_one_series_per_sweep_and_a_point_per_value() {
        let p = |sweep: &str, value: &str, ms, error| TradeoffPoint { sweep: sweep.into(), value: value.into(), frame_ms: ms, error };
        let points = [p("k_buffer", "1", 10.0, 1.0), p("k_buffer", "16", 20.0, 0.1), p("steps", "64", 5.0, 0.5)];
        let chart = tradeoff_chart(&points, "t");
        assert_eq!(chart.series.len(), 2);
        assert_eq!(chart.series[0].points.len(), 2);
        assert_eq!(chart.series[0].points[1].label.as_deref(), Some("16"));
        assert_eq!(tradeoff_csv(&points).lines().count(), 4);
    }
}
