//! Every command-line flag, in one place, with its help text.

use crate::settings::{RenderSettings, RendererKind, SettingValue, CAMERA_DISTANCE};
use clap::Parser;
use std::path::PathBuf;

fn parse_renderer(text: &str) -> Result<RendererKind, String> {
    RendererKind::parse_setting(text)
}

/// `--camera-distance`: a number of radii within `CAMERA_DISTANCE` (clap quotes the value).
fn parse_camera_distance(text: &str) -> Result<f32, String> {
    let d = f32::parse_setting(text)?;
    if CAMERA_DISTANCE.admits_f32(d) {
        Ok(d)
    } else {
        Err(format!("must {} radii", CAMERA_DISTANCE.rule()))
    }
}

/// A clap error as the one line vkhr prints for it: `vkhr: error: ` and clap's first line
/// (which names the flag), then a pointer to `--help`.
pub fn usage_error_line(error: &clap::Error) -> String {
    let text = error.to_string();
    let first = text.lines().map(str::trim).find(|l| !l.is_empty()).unwrap_or("bad usage");
    let first = first.strip_prefix("error: ").unwrap_or(first);
    format!("vkhr: error: {first} (see --help)")
}

fn after_help() -> String {
    format!(
        "{}\nINPUT is a .hair (Cem Yuksel), .tfx (AMD TressFX 3/4) or .tfxproj file, a .ron scene, or builtin:NAME \
         with NAME one of: {}.\n\nExit codes: 0 success, 2 bad input or usage, 1 any other failure \
         (for example no Vulkan device).\nEnvironment: VKHR_VALIDATE=1 enables the validation layer; RUST_LOG=info shows progress.",
        RenderSettings::help_text(),
        crate::hair::builtin_names().join(", ")
    )
}

/// Commands besides rendering INPUT.
#[derive(clap::Subcommand, Debug, Clone)]
pub enum Command {
    /// Speed against accuracy: run a preset of scenarios on the GPU, compare each with the
    /// reference renderer (mean FLIP), write results.csv, charts and index.html.
    Bench(crate::bench::command::BenchArgs),
}

#[derive(Parser, Debug, Clone)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
#[command(name = "vkhr", version, about = "Real-time hybrid hair rendering on Vulkan: strands close up, volumes far away.")]
#[command(after_help = after_help(), term_width = 0)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,

    /// Hair to render: .hair | .tfx | .tfxproj | .ron | builtin:NAME
    #[arg(value_name = "INPUT", default_value = "builtin:straight")]
    pub input: String,

    /// Render offscreen, no window. Without it (and without --screenshot, --stats, --export)
    /// vkhr opens the interactive viewer, or renders headless when there is no display.
    #[arg(long)]
    pub headless: bool,

    /// Viewer: present without waiting for vertical blank (IMMEDIATE or MAILBOX when offered).
    #[arg(long)]
    pub no_vsync: bool,

    /// Write the last frame to this PNG, then exit.
    #[arg(long, value_name = "PATH.png")]
    pub screenshot: Option<PathBuf>,

    /// Frames to render [headless default: 1]. The viewer quits after this many presented frames
    /// and prints its frame times and resident memory (default: it runs until Q).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    pub frames: Option<u32>,

    /// View width in pixels.
    #[arg(long, value_name = "W", default_value_t = 1280, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub width: u32,

    /// View height in pixels.
    #[arg(long, value_name = "H", default_value_t = 720, value_parser = clap::value_parser!(u32).range(1..=16384))]
    pub height: u32,

    /// raster | raymarch | hybrid | reference (the CPU path tracer; the same as --set renderer=...).
    #[arg(long, value_name = "KIND", value_parser = parse_renderer)]
    pub renderer: Option<RendererKind>,

    /// Camera distance in bounding-sphere radii, 0.001 to 100000 (below 1 the camera is inside
    /// the hair) [default: the hair fills about 60% of the view height].
    #[arg(long, value_name = "D", allow_negative_numbers = true, value_parser = parse_camera_distance)]
    pub camera_distance: Option<f32>,

    /// Set any render setting (repeatable); see the list below.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,

    /// Write the frame's report (GPU times per pass, memory, counts) as JSON.
    #[arg(long, value_name = "PATH.json")]
    pub stats: Option<PathBuf>,

    /// Write the loaded hair (follow strands included) as .hair and exit.
    #[arg(long, value_name = "PATH.hair")]
    pub export: Option<PathBuf>,

    /// Enable the Khronos validation layer (errors make the run fail).
    #[arg(long)]
    pub validate: bool,

    /// Use the first Vulkan device whose name contains this text.
    #[arg(long, value_name = "SUBSTRING")]
    pub gpu: Option<String>,
}
