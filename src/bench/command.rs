//! `vkhr bench`: runs a preset's scenarios on the GPU, compares them with cached reference
//! images, and writes `results.csv`, the charts (SVG and PNG), screenshots and `index.html`
//! into the output folder.

use super::figures;
use super::measure::{self, Measured};
use super::references;
use super::report::{self, Result as Row};
use super::scenarios::{self, Preset};
use crate::gpu::{ContextOptions, GpuContext};
use anyhow::{Context as _, Result};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// `vkhr bench`'s flags.
#[derive(clap::Args, Debug, Clone)]
pub struct BenchArgs {
    /// quick (CI, under a minute on a CPU driver) | distances (raster, raymarch and hybrid at
    /// 1.5..32 radii: the README's table) | shadows (each shadow model's term alone against the
    /// reference's transmittance) | lod (strand level of detail on and off at 1280x720) | rays
    /// (the raymarcher at one ray per pixel, per 2x2 pixels and auto, 1.5..8 radii, 1280x720) |
    /// standard (the accuracy study: every family on the
    /// ponytail, the bear and builtin:straight at 640x360) | paper (the reference program's
    /// queue at 1280x720).
    #[arg(long, default_value = "standard")]
    pub preset: String,
    /// Where results, charts and the reference cache go.
    #[arg(long, value_name = "DIR", default_value = "vkhr-bench")]
    pub out: PathBuf,
    /// Measured frames per scenario (instead of the preset's).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub frames: Option<u32>,
    /// Reference samples per pixel (instead of the preset's).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=65_536))]
    pub samples: Option<u32>,
    /// Run only the preset's scenes with this name (repeatable): ponytail, bear, straight,
    /// testhair1, curly.
    #[arg(long = "scene", value_name = "NAME")]
    pub scenes: Vec<String>,
    /// Enable the Khronos validation layer.
    #[arg(long)]
    pub validate: bool,
    /// Redraw the charts and index.html from DIR/results.csv of an earlier run of the same
    /// preset; nothing is rendered.
    #[arg(long)]
    pub charts_only: bool,
    /// Use the first Vulkan device whose name contains this text.
    #[arg(long, value_name = "SUBSTRING")]
    pub gpu: Option<String>,
}

/// What a run wrote.
pub struct Outcome {
    pub rows: Vec<Row>,
    pub out: PathBuf,
    pub charts: Vec<String>,
}

fn progress(total: u64) -> Option<indicatif::ProgressBar> {
    if !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        return None;
    }
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template("bench {bar:40} {pos}/{len} scenarios, {elapsed} (eta {eta}) {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    Some(bar)
}

pub fn run(args: &BenchArgs) -> Result<Outcome> {
    let mut preset = scenarios::preset(&args.preset)?;
    if let Some(frames) = args.frames {
        preset.frames = frames as usize;
    }
    if let Some(samples) = args.samples {
        preset.samples = samples;
    }
    if !args.scenes.is_empty() {
        preset.keep_scenes(&args.scenes)?;
    }
    if args.charts_only {
        let csv = args.out.join("results.csv");
        let text = std::fs::read_to_string(&csv).with_context(|| format!("{}: cannot read the results of an earlier run", csv.display()))?;
        let rows = super::reread::rows(&text).with_context(|| csv.display().to_string())?;
        let device = rows.first().map_or(String::from("?"), |r| r.device.split(" (").next().unwrap_or(&r.device).to_string());
        let charts = write_charts(&preset, &rows, &args.out, &device)?;
        return Ok(Outcome { rows, out: args.out.clone(), charts });
    }
    let options = ContextOptions { gpu: args.gpu.clone(), validate: args.validate, ..Default::default() }.with_env();
    let ctx = Arc::new(GpuContext::new(&options)?);
    let out = args.out.clone();
    std::fs::create_dir_all(out.join("images")).with_context(|| format!("{}: cannot create the output folder", out.display()))?;
    let rows = run_preset(&ctx, &preset, &out)?;
    let device = ctx.device_name.split(" (").next().unwrap_or(&ctx.device_name).to_string();
    let charts = write_outputs(&preset, &rows, &out, &device)?;
    if ctx.validation_errors() > 0 {
        anyhow::bail!("the validation layer reported {} errors (first: {:?})", ctx.validation_errors(), ctx.validation.messages().first());
    }
    Ok(Outcome { rows, out, charts })
}

fn run_preset(ctx: &Arc<GpuContext>, preset: &Preset, out: &Path) -> Result<Vec<Row>> {
    let cache = out.join("references");
    let bar = progress(preset.scenarios.len() as u64);
    let mut rows = Vec::with_capacity(preset.scenarios.len());
    for (scene_index, scene) in preset.scenes.iter().enumerate() {
        let scenarios: Vec<(usize, &scenarios::Scenario)> = preset.scenarios.iter().enumerate().filter(|(_, s)| s.scene == scene_index).collect();
        if scenarios.is_empty() {
            continue;
        }
        let content = crate::input::load_input(&scene.input)?.prepare();
        let (_, radius) = content.framing_sphere(&crate::settings::RenderSettings::default());
        // The scenarios measured together: with `interleave`, a run of one family at one
        // distance (the settings it compares), frame by frame in turn.
        let mut groups: Vec<Vec<(usize, &scenarios::Scenario)>> = Vec::new();
        for (index, scenario) in scenarios {
            match groups.last_mut() {
                Some(g) if preset.interleave && g[0].1.family == scenario.family && g[0].1.distance == scenario.distance => g.push((index, scenario)),
                _ => groups.push(vec![(index, scenario)]),
            }
        }
        let (w, h) = (preset.width, preset.height);
        for group in groups {
            if let Some(bar) = &bar {
                let names: Vec<String> = group.iter().map(|(_, s)| s.description()).collect();
                bar.set_message(format!("{} {}", scene.name, names.join(" | ")));
            }
            let cameras: Vec<_> = group.iter().map(|(_, s)| measure::camera(&content, &s.settings, s.distance, w, h)).collect();
            let what = || group.iter().map(|(_, s)| format!("{} {}", scene.name, s.description())).collect::<Vec<_>>().join(", ");
            // (A group of one is measured as it would be alone.)
            let pairs: Vec<_> = group.iter().zip(&cameras).map(|((_, s), c)| (&s.settings, c)).collect();
            let measured: Vec<Measured> = measure::measure_interleaved(ctx, &content, &pairs, w, h, preset.warmup, preset.frames).with_context(what)?;
            for (((index, scenario), camera), measured) in group.into_iter().zip(&cameras).zip(measured) {
                rows.push(row(ctx, preset, scene, radius, &cache, &content, out, index, scenario, camera, measured)?);
                if let Some(bar) = &bar {
                    bar.inc(1);
                }
            }
        }
    }
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    Ok(rows)
}

/// One scenario's row: its image written, compared with the reference where it is measured.
#[allow(clippy::too_many_arguments)]
fn row(
    ctx: &Arc<GpuContext>,
    preset: &Preset,
    scene: &scenarios::SceneSpec,
    radius: f32,
    cache: &Path,
    content: &crate::render::SceneContent,
    out: &Path,
    index: usize,
    scenario: &scenarios::Scenario,
    camera: &crate::render::camera::Camera,
    measured: Measured,
) -> Result<Row> {
    let (w, h) = (preset.width, preset.height);
    crate::image_io::write_png(&out.join("images").join(format!("{index}.png")), w, h, &measured.image)?;
    let (mut flip, mut flip_hair, mut noise, mut samples) = (None, None, None, None);
    if scenario.accuracy {
        let reference = references::get(cache, content, &scenario.settings, camera, w, h, preset.samples)?;
        flip = Some(crate::metrics::mean_flip(&reference.srgb, &measured.image, w, h));
        flip_hair = Some(crate::metrics::mean_flip_masked(&reference.srgb, &measured.image, w, h, &reference.hair_mask));
        noise = Some(reference.figures.noise_flip);
        samples = Some(reference.figures.samples);
    }
    Ok(Row {
        index,
        family: scenario.family.to_string(),
        description: scenario.description(),
        renderer: scenario.renderer(),
        scene: scene.name.clone(),
        width: w,
        height: h,
        distance_radii: scenario.distance,
        distance_world: scenario.distance * radius,
        value: scenario.value.clone(),
        x: scenario.x,
        hair_pixels: measured.hair_pixels,
        strands: measured.strands,
        samples_per_ray: measured.samples_per_ray,
        device: ctx.device_name.clone(),
        memory: measured.memory,
        passes: measured.passes,
        frame_ms: measured.frame_ms,
        ppll_fragments: measured.ppll_fragments,
        flip,
        flip_hair,
        reference_noise: noise,
        reference_samples: samples,
    })
}

/// results.csv, every chart (SVG and PNG) and index.html; returns the charts' stems.
pub fn write_outputs(preset: &Preset, rows: &[Row], out: &Path, device: &str) -> Result<Vec<String>> {
    std::fs::write(out.join("results.csv"), report::csv(rows)).with_context(|| format!("{}: cannot write results.csv", out.display()))?;
    write_charts(preset, rows, out, device)
}

/// Every chart (SVG and PNG) and index.html; returns the charts' stems.
pub fn write_charts(preset: &Preset, rows: &[Row], out: &Path, device: &str) -> Result<Vec<String>> {
    let scenes: Vec<String> = preset.scenes.iter().map(|s| s.name.clone()).collect();
    let mut listed = Vec::new();
    for (stem, caption, chart) in figures::charts(rows, &scenes, device) {
        super::chart::write(&chart, &out.join(&stem), (960, 600))?;
        listed.push((stem, caption));
    }
    let title = format!("vkhr bench: preset {} on {device}, {}x{}", preset.name, preset.width, preset.height);
    std::fs::write(out.join("index.html"), report::index_html(&title, rows, &scenes, &listed)).with_context(|| format!("{}: cannot write index.html", out.display()))?;
    Ok(listed.into_iter().map(|(s, _)| s).collect())
}
