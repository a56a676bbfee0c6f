//! Memory stays flat: 2,000 frames on each path (raster, raymarch, hybrid), animated so that
//! every per-frame pass runs, with host resident memory and device allocations sampled after
//! frame 100 and at the end. This file is its own test binary, so no other test shares the
//! process while it measures.

mod common;

use common::*;
use std::io::Write as _;
use glam::Vec3;
use vkhr::hair::prepare::prepare;
use vkhr::render::camera::Camera;
use vkhr::render::Renderer;
use vkhr::settings::RenderSettings;

const FRAMES: u64 = 2_000;
const WARM_UP: u64 = 100;
/// Host growth allowed from frame 100 to the end (allocator noise; a leak of 1 KiB a frame fails).
const HOST_GROWTH_KIB: i64 = 8 * 1024;

#[test]
fn memory_stays_flat_over_two_thousand_frames_on_every_path() {
    let ctx = context();
    let hair = patch_style(Vec3::new(0.0, 3.0, 0.0), 8, 0.5, 6.0, 4, Vec3::new(0.5, 0.35, 0.2));
    let prepared = prepare(&hair);
    let camera = Camera { eye: Vec3::new(0.0, 1.0, 12.0), target: Vec3::ZERO, up: Vec3::Y, fov_y: 0.8, aspect: 1.0, near: 0.5, far: 40.0 };
    for renderer_kind in ["raster", "raymarch", "hybrid"] {
        // Straight to the process's stderr (not the test harness's capture), so a log shows
        // which path was running if the process dies.
        let _ = writeln!(std::io::stderr(), "soak: {renderer_kind} starts");
        let mut settings = RenderSettings::default();
        // A 16-voxel grid: memory is under test, and the automatic grid of a small hair (64
        // voxels) voxelized 2,000 animated times would make this test the suite's slowest.
        for a in [format!("renderer={renderer_kind}"), "animate=on".into(), "lod_near=0.5".into(), "lod_far=100".into(), "volume_resolution=16".into()] {
            settings.apply(&a).unwrap();
        }
        let mut renderer = Renderer::new(ctx.clone(), &prepared, &hair.shading, &settings, &camera, 32, 32).expect("renderer");
        let report = vkhr::soak::run(&mut renderer, &settings, &camera, FRAMES, WARM_UP).expect("frames");
        eprintln!(
            "{renderer_kind}: RSS {} KiB at frame {WARM_UP}, {} KiB at frame {FRAMES}; device {} B / {} B; {:.1} frames/s",
            report.warm.resident_kib,
            report.end.resident_kib,
            report.warm.device_bytes,
            report.end.device_bytes,
            FRAMES as f64 / report.seconds
        );
        assert!(report.resident_growth_kib() < HOST_GROWTH_KIB, "{renderer_kind}: host memory grew {} KiB over {FRAMES} frames", report.resident_growth_kib());
        assert_eq!(report.device_growth_bytes(), 0, "{renderer_kind}: device memory grew");
        assert_eq!(report.warm.device_objects, report.end.device_objects, "{renderer_kind}: GPU objects leaked");
    }
    assert_no_validation_errors(&ctx.validation);
}
