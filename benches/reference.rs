//! Reference path tracer benchmark: the TressFX ponytail at 640x360 from the default camera,
//! shadows and AO on, `VKHR_REFERENCE_SAMPLES` (default 256) samples per pixel, on every core
//! rayon finds. Prints the BVH build, the render time, rays per second and the noise FLIP
//! (between the two half images) as a table; writes `target/bench-reference.png`.
//!
//! `cargo bench --bench reference` (VKHR_BENCH_SIZE=WxH changes the size).

use std::time::Instant;
use vkhr::reference::{self, ReferenceOptions, ReferenceScene};
use vkhr::render::camera::Camera;
use vkhr::settings::RenderSettings;

fn main() -> anyhow::Result<()> {
    let (width, height) = match std::env::var("VKHR_BENCH_SIZE") {
        Ok(_) => vkhr::bench::size_from_env(),
        Err(_) => (640, 360),
    };
    let samples: u32 = std::env::var("VKHR_REFERENCE_SAMPLES").ok().and_then(|v| v.parse().ok()).unwrap_or(256);
    let assets = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/assets/tressfx/ponytail/ponytail.tfxproj");
    let input = if std::path::Path::new(assets).exists() {
        assets.to_string()
    } else {
        eprintln!("reference bench: {assets} is missing; using builtin:straight");
        "builtin:straight".to_string()
    };
    let loaded = vkhr::input::load_input(&input).map_err(|e| anyhow::anyhow!("{e}"))?;
    let content = loaded.prepare();
    let mut settings = RenderSettings::default();
    settings.apply(&format!("reference_samples={samples}"))?;
    let (center, radius) = content.framing_sphere(&settings);
    let camera = Camera::framing(center, radius, None, &settings, width as f32 / height as f32);
    let ao_radius = reference::gpu_ao_radius(&content, &settings);

    let start = Instant::now();
    let scene = ReferenceScene::new(&content, &settings, &camera, width, height)?;
    let build = start.elapsed().as_secs_f64();
    let threads = rayon::current_num_threads();
    eprintln!(
        "reference bench: {} segments, {} primitives, {} BVH nodes, {width}x{height}, {samples} spp, {threads} threads, AO radius {ao_radius:.4}",
        content.segments(),
        scene.primitives(),
        scene.nodes()
    );
    let image = reference::render(&scene, &settings, &ReferenceOptions::new(&settings, ao_radius))?;
    let hair = image.hair_mask.iter().filter(|&&m| m).count();
    let inside = vkhr::metrics::mean_flip_masked(&image.half_srgb(0), &image.half_srgb(1), width, height, &image.hair_mask);
    println!("{:<28} {:>10}", "case", "ponytail");
    let rows: [(&str, String); 10] = [
        ("size", format!("{width}x{height}")),
        ("samples per pixel", format!("{}", image.samples)),
        ("threads", format!("{threads}")),
        ("BVH build s", format!("{build:.2}")),
        ("render s", format!("{:.2}", image.seconds)),
        ("rays", format!("{}", image.rays)),
        ("Mrays/s", format!("{:.2}", image.rays as f64 / image.seconds / 1e6)),
        ("hair pixels", format!("{hair}")),
        ("noise FLIP (halves)", format!("{:.4}", image.noise_flip)),
        ("noise FLIP inside hair", format!("{inside:.4}")),
    ];
    for (name, value) in rows {
        println!("{name:<28} {value:>10}");
    }
    let out = std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/target/bench-reference.png"));
    vkhr::image_io::write_png(out, width, height, &image.srgb)?;
    eprintln!("wrote {}", out.display());
    Ok(())
}
