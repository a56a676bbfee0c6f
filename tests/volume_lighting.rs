//! The volume's lighting caches (AO and light transmittance once per cell, render/volume:
//! `lighting_cell`) against the reference's AO rays through the same strands, on close views
//! of real hair, where the grid is over 128 voxels along a side.

mod common;

use common::*;
use vkhr::bench::{measure, references};
use vkhr::settings::RenderSettings;

fn settings(assignments: &[&str]) -> RenderSettings {
    let mut s = RenderSettings::default();
    for a in ["renderer=raster", "shading=ao", "shadows=none", "strand_lod=off"].iter().chain(assignments) {
        s.apply(a).unwrap_or_else(|e| panic!("{a}: {e}"));
    }
    s
}

fn bytes_of(m: &measure::Measured, name: &str) -> u64 {
    m.memory.iter().find(|(n, _)| *n == name).unwrap_or_else(|| panic!("no {name} in {:?}", m.memory)).1
}

/// About the voxels per lighting cell: the density volume holds 2 bytes per voxel, each
/// lighting cache 1 per cell (allocations pad: a cell of 2³ reads 5.9 here, one of 4³ 23).
fn voxels_per_cell(m: &measure::Measured) -> f64 {
    bytes_of(m, "density_volume") as f64 / (2.0 * bytes_of(m, "ao_volume") as f64)
}

/// Read between lighting cells of 4 voxels, the AO of a strand at the hair's surface took much
/// of its light from the near-empty cells around it. Measured here before cells of 2: the
/// ponytail at 3 radii +20.1%, the bear at 2 +22.3%. Now +8.5% and +6.0%. Moving hair
/// relights every frame and keeps the coarser cells, so its frame time stays bounded.
#[test]
fn the_cached_ambient_occlusion_passes_the_references_light_close_up() {
    let ctx = context();
    let (w, h) = (640, 360);
    let cache = std::env::temp_dir().join(format!("vkhr-volume-lighting-{}", std::process::id()));
    let still = settings(&[]);
    let moving = settings(&["animate=on", "animation_amplitude=0"]);
    for (file, distance) in [("ponytail/ponytail.tfxproj", 3.0), ("bear/bear.tfxproj", 2.0)] {
        let path = shared_assets().join(file);
        let content = vkhr::input::load_input(path.to_str().unwrap()).expect(file).prepare();
        let camera = measure::camera(&content, &still, distance, w, h);
        let reference = references::get(&cache, &content, &still, &camera, w, h, 32).expect("reference");
        let m = measure::measure(&ctx, &content, &still, &camera, w, h, 0, 1).expect("render");
        // The grid is over 2M voxels (over 128 along a side), lit in cells of 2³.
        let voxels = bytes_of(&m, "density_volume") / 2;
        assert!(voxels > 2_000_000, "{file}: a grid of {voxels} voxels");
        let per_cell = voxels_per_cell(&m);
        assert!((4.0..=8.0).contains(&per_cell), "{file}: {per_cell} voxels per lighting cell");
        let (truth, ao) = (mean_linear_red(&reference.srgb, &reference.hair_mask), mean_linear_red(&m.image, &reference.hair_mask));
        eprintln!("{file} at {distance} radii: mean light inside the hair, reference {truth:.4}, cached AO {ao:.4} ({:+.1}%)", 100.0 * (ao / truth - 1.0));
        assert!((ao / truth - 1.0).abs() < 0.12, "{file}: the cached AO passes {ao:.4} where the reference passes {truth:.4}");
        // The same view with the hair moving: cells of 4³.
        let m = measure::measure(&ctx, &content, &moving, &camera, w, h, 0, 1).expect("render");
        let per_cell = voxels_per_cell(&m);
        assert!(per_cell > 16.0 && per_cell <= 64.0, "{file}, moving: {per_cell} voxels per lighting cell");
    }
    let _ = std::fs::remove_dir_all(&cache);
    assert_no_validation_errors(&ctx.validation);
}
