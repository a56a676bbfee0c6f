//! Volume path benchmark: voxelize, raymarch and raster per-pass GPU times at a near and a
//! far distance for the TressFX ponytail and bear, and the speed-up of the raymarcher over
//! the rasterizer at each, measured in one run (the paper: about 2x near, 5x far on a GPU).
//! Still hair is voxelized once; moving hair (`animate`) every frame, from the strand level
//! of detail's subset or (`strand_lod=off`) from every strand: its voxelize share of the
//! raymarched frame (goal: at most 15%) is a ratio within each frame.
//!
//! `cargo bench --bench volume` (VKHR_BENCH_SIZE=WxH, VKHR_BENCH_FRAMES=N). Writes
//! `target/bench-volume.csv`.

use std::sync::Arc;
use vkhr::bench::{self, Case, Row};
use vkhr::gpu::{ContextOptions, GpuContext};
use vkhr::settings::RenderSettings;

fn settings(assignments: &[&str]) -> RenderSettings {
    let mut s = RenderSettings::default();
    for a in assignments {
        s.apply(a).expect("valid setting");
    }
    s
}

fn main() -> anyhow::Result<()> {
    let (width, height) = bench::size_from_env();
    let frames = bench::frames_from_env(3);
    let assets = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/tressfx");
    let mut inputs: Vec<(&str, String)> = [("ponytail", "ponytail/ponytail.tfxproj"), ("bear", "bear/bear.tfxproj")]
        .into_iter()
        .map(|(n, f)| (n, format!("{assets}/{f}")))
        .filter(|(_, p)| std::path::Path::new(p).exists())
        .collect();
    if inputs.is_empty() {
        eprintln!("volume bench: {assets} is missing; using builtin:straight");
        inputs.push(("straight", "builtin:straight".into()));
    }
    let raster = settings(&[]);
    let raymarch = settings(&["renderer=raymarch", "shadows=volume"]);
    let moving = settings(&["renderer=raymarch", "shadows=volume", "animate=on"]);
    let moving_every_strand = settings(&["renderer=raymarch", "shadows=volume", "animate=on", "strand_lod=off"]);
    let methods = [("raster", &raster), ("raymarch", &raymarch), ("moving", &moving), ("moving, all", &moving_every_strand)];
    let mut cases = Vec::new();
    for (name, input) in &inputs {
        for (where_, distance) in [("near", 2.0), ("far", 8.0)] {
            for (method, s) in methods {
                cases.push(Case { label: format!("{name} {where_} {method}"), input: input.clone(), settings: s.clone(), distance });
            }
        }
    }
    let ctx = Arc::new(GpuContext::new(&ContextOptions::default().with_env())?);
    eprintln!("volume bench on {} at {width}x{height}, {frames} frames after 1 warm-up", ctx.device_name);
    let rows = bench::run(&ctx, &cases, width, height, 1, frames)?;
    print!("{}", bench::table(&rows));
    println!();
    println!(
        "{:<18} {:>12} {:>12} {:>9} {:>24} {:>24}",
        "case", "raster ms", "raymarch ms", "speed-up", "moving: voxelize share", "every strand: share"
    );
    let share = |r: &Row| 100.0 * r.passes.iter().find(|(n, _)| *n == "voxelize").map_or(0.0, |(_, ms)| *ms) / r.frame_ms;
    for group in rows.chunks(methods.len()) {
        let [r, m, moving, all]: &[Row; 4] = group.try_into().expect("a row per method");
        println!(
            "{:<18} {:>12.1} {:>12.1} {:>8.2}x {:>23.1}% {:>23.1}%",
            r.case.label.trim_end_matches(" raster"),
            r.frame_ms,
            m.frame_ms,
            r.frame_ms / m.frame_ms,
            share(moving),
            share(all)
        );
    }
    std::fs::create_dir_all("target")?;
    std::fs::write("target/bench-volume.csv", bench::csv(&rows))?;
    eprintln!("wrote target/bench-volume.csv");
    Ok(())
}
