//! Memory over a long run: 10,000 frames (`VKHR_SOAK_FRAMES` to change it) on each path,
//! animated, with host resident memory and device allocations at frame 100 and at the end.
//! The soak test runs the same for 2,000 frames; this is the figure the README quotes.
//!
//! `cargo bench --bench soak`. `VKHR_SOAK_INPUT` renders other hair (default: a patch of
//! 400 strands, so that the run takes minutes on a CPU driver and measures the renderer's
//! per-frame work, not the strands); `VKHR_BENCH_SIZE=WxH` sets the view (default 64x64).

use std::sync::Arc;
use vkhr::gpu::{ContextOptions, GpuContext};
use vkhr::hair::prepare::prepare;
use vkhr::render::camera::Camera;
use vkhr::render::Renderer;
use vkhr::settings::RenderSettings;

fn main() -> anyhow::Result<()> {
    let frames: u64 = std::env::var("VKHR_SOAK_FRAMES").ok().and_then(|s| s.parse().ok()).unwrap_or(10_000);
    let (width, height) = std::env::var("VKHR_BENCH_SIZE").map(|_| vkhr::bench::size_from_env()).unwrap_or((64, 64));
    let (input, style) = match std::env::var("VKHR_SOAK_INPUT") {
        Ok(input) => {
            let style = vkhr::hair::load(&input)?.0;
            (input, style)
        }
        Err(_) => ("a 20x20 patch".to_string(), patch(20, 8)),
    };
    let hair = prepare(&style);
    let ctx = Arc::new(GpuContext::new(&ContextOptions::default().with_env())?);
    println!("soak on {}: {input} ({} strands) at {width}x{height}, {frames} frames per path", ctx.device_name, hair.strands);
    println!("| path | RSS at frame 100 | RSS at frame {frames} | growth | device bytes at 100 / end | frames/s |");
    println!("| --- | --- | --- | --- | --- | --- |");
    for kind in ["raster", "raymarch", "hybrid"] {
        let mut settings = RenderSettings::default();
        for a in [format!("renderer={kind}"), "animate=on".into(), "lod_near=0.5".into(), "lod_far=100".into()] {
            settings.apply(&a)?;
        }
        let (center, radius) = vkhr::render::framing_sphere(&hair, &settings);
        let camera = Camera::framing(center, radius, Some(3.0), &settings, width as f32 / height as f32);
        let mut renderer = Renderer::new(ctx.clone(), &hair, &style.shading, &settings, &camera, width, height)?;
        let report = vkhr::soak::run(&mut renderer, &settings, &camera, frames, 100)?;
        println!(
            "| {kind} | {:.1} MiB | {:.1} MiB | {:+.2} MiB | {} / {} | {:.0} |",
            report.warm.resident_kib as f64 / 1024.0,
            report.end.resident_kib as f64 / 1024.0,
            report.resident_growth_kib() as f64 / 1024.0,
            report.warm.device_bytes,
            report.end.device_bytes,
            frames as f64 / report.seconds
        );
    }
    Ok(())
}

/// `side` x `side` straight strands of `segments` segments hanging from y = 3.
fn patch(side: u32, segments: u32) -> vkhr::hair::HairStyle {
    let mut points = Vec::new();
    for i in 0..side {
        for j in 0..side {
            let (x, z) = (i as f32 * 0.3 - side as f32 * 0.15, j as f32 * 0.3 - side as f32 * 0.15);
            points.extend((0..=segments).map(|k| glam::Vec3::new(x, 3.0 - 6.0 * k as f32 / segments as f32, z)));
        }
    }
    vkhr::hair::HairStyle {
        name: "patch".into(),
        strand_segments: vec![segments; (side * side) as usize],
        points,
        thickness: None,
        transparency: None,
        colors: None,
        default_thickness: vkhr::hair::DEFAULT_THICKNESS,
        default_transparency: 0.0,
        default_color: vkhr::hair::DEFAULT_COLOR,
        info: String::new(),
        shading: Default::default(),
    }
}
