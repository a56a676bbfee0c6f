//! Strand rasterizer benchmark: per-pass GPU times (shadow map, strands, resolve, ...) for
//! the TressFX ponytail and `builtin:straight` at three camera distances, and the linked-list
//! pool's memory against the reference's fixed 32-nodes-per-pixel allocation.
//!
//! `cargo bench --bench raster` (VKHR_BENCH_SIZE=WxH, VKHR_BENCH_FRAMES=N to change the
//! defaults 1280x720 and 5). Writes `target/bench-raster.csv`. Absolute times mean
//! something only on a real GPU; on lavapipe compare ratios.

use std::sync::Arc;
use vkhr::bench::{self, Case};
use vkhr::gpu::{ContextOptions, GpuContext};
use vkhr::settings::RenderSettings;

fn main() -> anyhow::Result<()> {
    let (width, height) = bench::size_from_env();
    let frames = bench::frames_from_env(5);
    let ponytail = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/tressfx/ponytail/ponytail.tfxproj");
    let mut inputs = vec![("straight", "builtin:straight".to_string())];
    if std::path::Path::new(ponytail).exists() {
        inputs.insert(0, ("ponytail", ponytail.to_string()));
    } else {
        eprintln!("raster bench: {ponytail} is missing; skipping the ponytail");
    }
    let mut cases = Vec::new();
    for (name, input) in &inputs {
        for (where_, distance) in [("near", 2.0), ("mid", 4.0), ("far", 8.0)] {
            cases.push(Case {
                label: format!("{name} {where_}"),
                input: input.clone(),
                settings: RenderSettings::default(),
                distance,
            });
        }
    }
    let ctx = Arc::new(GpuContext::new(&ContextOptions::default().with_env())?);
    eprintln!("raster bench on {} at {width}x{height}, {frames} frames after 1 warm-up", ctx.device_name);
    let rows = bench::run(&ctx, &cases, width, height, 1, frames)?;
    print!("{}", bench::table(&rows));
    std::fs::create_dir_all("target")?;
    std::fs::write("target/bench-raster.csv", bench::csv(&rows))?;
    eprintln!("wrote target/bench-raster.csv");
    Ok(())
}
