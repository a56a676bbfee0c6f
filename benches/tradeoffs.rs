//! Speed against accuracy: sweeps of the knobs that trade one for the other, each point a
//! median GPU frame time and the mean image error against the sweep's most accurate setting,
//! charted with plotters as SVG and PNG (time on x, error on y).
//!
//! - `k_buffer` 1..32 against 64 (sorted fragments per pixel, strands);
//! - `volume_resolution` 32..192 against 256 (raymarcher);
//! - `raymarch_steps` 32..512 against 1024 (raymarcher, early exit and skipping on).
//!
//! `cargo bench --bench tradeoffs` (VKHR_BENCH_SIZE=WxH, default 640x360;
//! VKHR_BENCH_FRAMES=N, default 2). Writes `target/bench-tradeoffs.csv`, `.svg` and `.png`.

use std::sync::Arc;
use vkhr::bench;
use vkhr::gpu::{ContextOptions, GpuContext};
use vkhr::settings::RenderSettings;

fn with(base: &[&str], extra: &str) -> RenderSettings {
    let mut s = RenderSettings::default();
    for a in base.iter().copied().chain(std::iter::once(extra)) {
        s.apply(a).expect("valid setting");
    }
    s
}

fn main() -> anyhow::Result<()> {
    let (width, height) = std::env::var("VKHR_BENCH_SIZE").map(|_| bench::size_from_env()).unwrap_or((640, 360));
    let frames = bench::frames_from_env(2);
    let ctx = Arc::new(GpuContext::new(&ContextOptions::default().with_env())?);
    eprintln!("trade-off bench on {} at {width}x{height}", ctx.device_name);
    let mut points = Vec::new();

    let raster = ["renderer=raster"];
    let ks = [1, 2, 4, 8, 16, 32].map(|k| (k.to_string(), with(&raster, &format!("k_buffer={k}"))));
    points.extend(bench::tradeoff(&ctx, "builtin:straight", 3.0, width, height, frames, "k_buffer", &with(&raster, "k_buffer=64"), &ks)?);

    let march = ["renderer=raymarch", "shadows=volume"];
    let resolutions = [32, 64, 128, 192].map(|r| (r.to_string(), with(&march, &format!("volume_resolution={r}"))));
    let best = with(&march, "volume_resolution=256");
    points.extend(bench::tradeoff(&ctx, "builtin:straight", 3.0, width, height, frames, "volume_resolution", &best, &resolutions)?);

    let fixed = ["renderer=raymarch", "shadows=volume", "volume_resolution=128"];
    let steps = [32, 64, 128, 256, 512].map(|n| (n.to_string(), with(&fixed, &format!("raymarch_steps={n}"))));
    let best = with(&fixed, "raymarch_steps=1024");
    points.extend(bench::tradeoff(&ctx, "builtin:straight", 3.0, width, height, frames, "raymarch_steps", &best, &steps)?);

    std::fs::create_dir_all("target")?;
    std::fs::write("target/bench-tradeoffs.csv", bench::tradeoff_csv(&points))?;
    let device = ctx.device_name.split(" (").next().unwrap_or(&ctx.device_name);
    let title = format!("vkhr speed vs accuracy: builtin:straight, 3 radii, {width}x{height}, {device}");
    bench::chart::write(&bench::tradeoff_chart(&points, &title), std::path::Path::new("target/bench-tradeoffs"), (900, 560))?;
    print!("{}", bench::tradeoff_csv(&points));
    eprintln!("wrote target/bench-tradeoffs.csv, .svg and .png");
    Ok(())
}
