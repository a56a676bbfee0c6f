//! The program: load, then open the viewer or render headless and write what was asked for. Errors are classified so
//! that `main` maps them to exit codes (2 for bad input or usage, 1 otherwise).

use crate::cli::Cli;
use crate::gpu::context::GpuChoiceError;
use crate::gpu::{ContextOptions, GpuContext};
use crate::hair::{self, LoadError};
use crate::input::{is_scene, settings_over};
use crate::scene_edit::EditableScene;
use crate::render::{Renderer, Submission};
use crate::settings::{RenderSettings, SettingError, SettingsDraft};
use crate::stats::{self, LoadStats, Stats};
use anyhow::{Context as _, Result};
use std::sync::Arc;

/// A mistake in how the program was called: exit code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

/// Exit code for an error: 2 for the user's input, 1 for anything else.
pub fn exit_code(error: &anyhow::Error) -> i32 {
    let user = error.chain().any(|e| {
        e.is::<UsageError>()
            || e.is::<LoadError>()
            || e.is::<SettingError>()
            || e.is::<GpuChoiceError>()
            || e.is::<crate::render::limits::LimitError>()
    });
    if user {
        2
    } else {
        1
    }
}

pub fn run(cli: &Cli) -> Result<()> {
    if let Some(crate::cli::Command::Bench(args)) = &cli.command {
        let outcome = crate::bench::command::run(args)?;
        println!(
            "vkhr bench: {} scenarios, {} charts -> {}",
            outcome.rows.len(),
            outcome.charts.len(),
            outcome.out.join("index.html").display()
        );
        return Ok(());
    }
    // A scene brings its hair, settings and camera; the command line still has the last word.
    // (Plain hair loads after the settings are checked, as before: usage errors come first.)
    let (scene_settings, scene_hair, cli) = if is_scene(&cli.input) {
        let editable = EditableScene::load(&cli.input)?;
        let loaded = (editable.loaded()?, editable);
        let extras = loaded.0.scene.clone().expect("a scene");
        let mut cli = cli.clone();
        cli.camera_distance = cli.camera_distance.or(extras.camera_distance);
        (extras.settings, Some(loaded), cli)
    } else {
        (SettingsDraft::default(), None, cli.clone())
    };
    let cli = &cli;
    let settings = settings_over(scene_settings, cli).map_err(|e| {
        // A scene's settings were checked field by field when it loaded; what fails now is the
        // whole, or a --set: name the scene, and the command line if it had a part.
        let error = anyhow::Error::from(e);
        match (is_scene(&cli.input), cli.set.is_empty() && cli.renderer.is_none()) {
            (true, true) => error.context(cli.input.clone()),
            (true, false) => error.context(format!("{} with --renderer/--set", cli.input)),
            (false, _) => error,
        }
    })?;
    if let Some(d) = cli.camera_distance {
        // clap checks the flag and `scene::parse` the scene's; this covers a `Cli` built in code.
        crate::settings::check_camera_distance(d).map_err(|problem| UsageError(format!("--camera-distance: {problem}")))?;
    }

    let (loaded, editable) = match scene_hair {
        Some(loaded) => loaded,
        None => {
            let editable = EditableScene::load(&cli.input)?;
            (editable.loaded()?, editable)
        }
    };
    let report = &loaded.report;
    crate::input::report_to_stderr(&cli.input, report);

    if let Some(path) = &cli.export {
        let style = loaded.merged_style(&cli.input);
        hair::yuksel::write_file(&style, path)?;
        println!(
            "wrote {} ({} strands, {} points)",
            path.display(),
            style.strands(),
            style.points.len()
        );
        return Ok(());
    }

    let content = loaded.prepare();
    let reference = settings.renderer == crate::settings::RendererKind::Reference;
    if reference && (cli.headless || cli.screenshot.is_some() || cli.stats.is_some()) {
        // The CPU path tracer needs no GPU.
        let aspect = cli.width as f32 / cli.height as f32;
        let camera = content.camera(&settings, cli.camera_distance, aspect);
        let target = crate::reference::headless::HeadlessTarget { input: &cli.input, screenshot: cli.screenshot.as_deref(), stats: cli.stats.as_deref() };
        crate::reference::headless::run(&content, &settings, &camera, cli.width, cli.height, &target)?;
        return Ok(());
    }
    if !cli.headless && cli.screenshot.is_none() && cli.stats.is_none() {
        match crate::viewer::event_loop() {
            Ok(event_loop) => return crate::viewer::run(event_loop, cli, settings, content, editable),
            Err(reason) => eprintln!("vkhr: no display ({reason}); rendering headless"),
        }
    }
    let options = ContextOptions { gpu: cli.gpu.clone(), validate: cli.validate, ..Default::default() }.with_env();
    let ctx = Arc::new(GpuContext::new(&options)?);
    let validation = ctx.validation.clone();
    let device = ctx.device_name.clone();

    let (width, height) = (cli.width, cli.height);
    let aspect = width as f32 / height as f32;
    let (_, radius) = content.framing_sphere(&settings);
    let camera = content.camera(&settings, cli.camera_distance, aspect);
    let submission = if cli.stats.is_some() { Submission::PerPass } else { Submission::Single };

    let mut renderer = Renderer::for_scene(ctx, &content.refs(), &content.meshes, &settings, &camera, width, height)?;
    let mut output = None;
    let frames = cli.frames.unwrap_or(1);
    for frame in 0..frames {
        let last = frame + 1 == frames;
        output = Some(renderer.render(&settings, &camera, submission, last && cli.screenshot.is_some())?);
    }
    let output = output.expect("at least one frame");
    let memory = renderer.memory();
    drop(renderer);

    if let Some(path) = &cli.screenshot {
        let pixels = output.pixels.as_deref().expect("read back");
        crate::image_io::write_png(path, width, height, pixels)?;
    }
    let errors = validation.errors();
    if let Some(path) = &cli.stats {
        let stats = Stats {
            device: device.clone(),
            input: cli.input.clone(),
            renderer: crate::settings::SettingValue::show_setting(&settings.renderer),
            strands: content.strands(),
            segments: content.segments(),
            styles: content.styles.len(),
            meshes: content.meshes.len(),
            width,
            height,
            frames,
            camera_distance: (camera.eye - camera.target).length() / radius,
            frame_ms: output.frame_ms,
            passes: stats::ordered_ms(&output.passes),
            memory: stats::ordered_bytes(&memory),
            memory_total: memory.iter().map(|(_, b)| b).sum(),
            hair_pixels: output.hair_pixels,
            ppll: output.ppll,
            volume: output.volume,
            lod: output.lod.clone(),
            reference_ppll_bytes: crate::render::ppll::reference_bytes(width, height),
            validation_errors: errors,
            validation_warnings: validation.warnings(),
            load: LoadStats {
                dropped_strands: report.dropped_strands,
                notes: report.warnings.iter().chain(&report.notes).cloned().collect(),
            },
            settings: settings_json(&settings),
        };
        let text = serde_json::to_string_pretty(&stats)?;
        std::fs::write(path, text + "\n").with_context(|| format!("{}: cannot write the stats", path.display()))?;
    }
    println!(
        "vkhr: {} ({} strands, {} segments) at {width}x{height} on {device}: {:.1} ms GPU, {:.1}% hair pixels{}",
        cli.input,
        content.strands(),
        content.segments(),
        output.frame_ms,
        100.0 * output.hair_pixels as f64 / (width as f64 * height as f64),
        cli.screenshot.as_ref().map(|p| format!(" -> {}", p.display())).unwrap_or_default()
    );
    if errors > 0 {
        anyhow::bail!("the validation layer reported {errors} errors (first: {:?})", validation.messages().first());
    }
    Ok(())
}

fn settings_json(settings: &RenderSettings) -> serde_json::Map<String, serde_json::Value> {
    RenderSettings::names()
        .into_iter()
        .map(|name| (name.to_string(), serde_json::Value::from(settings.get(name).unwrap_or_default())))
        .collect()
}



