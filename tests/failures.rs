//! Nothing leaks, whatever fails: a failure is injected at every GPU object creation and
//! allocation of renderer construction and of each rebuild, and each must come back as a
//! one-line error that leaves no live object, no allocated byte and no validation error
//! behind; after a failed rebuild the renderer keeps rendering.

mod common;

use common::*;
use glam::Vec3;
use std::sync::Arc;
use vkhr::gpu::device::InjectedFailure;
use vkhr::gpu::GpuContext;
use vkhr::hair::prepare::prepare;
use vkhr::mesh::Mesh;
use vkhr::render::camera::Camera;
use vkhr::render::{PreparedStyle, Renderer, SceneContent, Submission};
use vkhr::settings::RenderSettings;

fn settings(assignments: &[&str]) -> RenderSettings {
    let mut s = RenderSettings::default();
    for a in assignments {
        s.apply(a).unwrap_or_else(|e| panic!("{e}"));
    }
    s
}

/// Two small styles and a floor: every pass of the renderer gets built.
fn content() -> SceneContent {
    let near = patch_style(Vec3::new(0.0, 4.0, 0.0), 6, 0.5, 6.0, 3, Vec3::new(0.6, 0.4, 0.2));
    let far = patch_style(Vec3::new(4.0, 4.0, -3.0), 4, 0.5, 5.0, 2, Vec3::new(0.3, 0.3, 0.3));
    let floor = Mesh {
        name: "floor".into(),
        positions: vec![Vec3::new(-6.0, -2.5, -6.0), Vec3::new(6.0, -2.5, -6.0), Vec3::new(6.0, -2.5, 6.0), Vec3::new(-6.0, -2.5, 6.0)],
        normals: vec![Vec3::Y; 4],
        indices: vec![0, 2, 1, 0, 3, 2],
        albedo: Vec3::splat(0.5),
    };
    let style = |h: &vkhr::hair::HairStyle| PreparedStyle { hair: prepare(h), hints: Default::default(), width: None };
    SceneContent { styles: vec![style(&near), style(&far)], meshes: vec![floor], ..Default::default() }
}

fn camera() -> Camera {
    Camera { eye: Vec3::new(0.0, 2.0, 14.0), target: Vec3::new(1.0, 1.0, 0.0), up: Vec3::Y, fov_y: 45f32.to_radians(), aspect: 1.0, near: 0.5, far: 60.0 }
}

const SIZE: u32 = 48;

fn build(ctx: &Arc<GpuContext>, content: &SceneContent, settings: &RenderSettings) -> anyhow::Result<Renderer> {
    build_sized(ctx, content, settings, SIZE)
}

fn build_sized(ctx: &Arc<GpuContext>, content: &SceneContent, settings: &RenderSettings, size: u32) -> anyhow::Result<Renderer> {
    Renderer::for_scene(ctx.clone(), &content.refs(), &content.meshes, settings, &camera(), size, size)
}

/// The device's objects and allocated bytes now.
fn device_state(ctx: &GpuContext) -> (i64, u64) {
    (ctx.live_objects(), ctx.allocated_bytes())
}

/// What must come back after a failure: the injected error, on one line; and the device in
/// one of the states it may be in (objects and bytes), so nothing half-made stays behind.
fn assert_clean_failure(ctx: &GpuContext, result: anyhow::Result<()>, states: &[(i64, u64)], what: &str) {
    let error = match result {
        Ok(()) => panic!("{what}: the injected failure did not come back as an error"),
        Err(e) => e,
    };
    assert!(error.chain().any(|e| e.is::<InjectedFailure>()), "{what}: another error: {error:#}");
    let line = format!("{error:#}");
    assert!(!line.contains('\n'), "{what}: the error is not one line: {line}");
    let now = device_state(ctx);
    assert!(states.contains(&now), "{what}: {line}: the device holds {now:?}, none of {states:?}: something leaked");
}

#[test]
fn a_failure_at_any_creation_of_construction_leaks_nothing() {
    let ctx = context();
    let content = content();
    // Hybrid with animation and meshes: every pass and resource type is made.
    let settings = settings(&["renderer=hybrid", "lod_near=0.1", "lod_far=100", "animate=on"]);
    let (live, bytes) = (ctx.live_objects(), ctx.allocated_bytes());
    let built = {
        let before = ctx.creations();
        let mut renderer = build(&ctx, &content, &settings).expect("a renderer without injected failures");
        let built = ctx.creations() - before;
        let frame = renderer.render(&settings, &camera(), Submission::Single, false).expect("a frame");
        assert!(frame.lod.raster_instances > 0 && frame.lod.volume_instances > 0, "both paths are built and run");
        built
    };
    assert_eq!((ctx.live_objects(), ctx.allocated_bytes()), (live, bytes), "a renderer gives everything back");
    assert_eq!(ctx.allocations(), 0, "the allocator holds nothing");
    assert!(built > 40, "construction made only {built} objects: is the hook counting?");
    for k in 0..built {
        ctx.fail_at(Some(k));
        let result = build(&ctx, &content, &settings).map(drop);
        ctx.fail_at(None);
        assert_clean_failure(&ctx, result, &[(live, bytes)], &format!("failure at creation {k} of {built}"));
    }
    assert_no_validation_errors(&ctx.validation);
}

/// A rebuild that fails at creation `k` (of the rebuild or of the frame after it) leaves the
/// renderer either as it was or fully rebuilt, and rendering.
fn check_rebuild(name: &str, base: &RenderSettings, changed: &RenderSettings) {
    let ctx = context();
    let content = content();
    let (live, bytes) = device_state(&ctx);
    {
        let mut renderer = build(&ctx, &content, base).expect("renderer");
        let reference = renderer.render(base, &camera(), Submission::Single, true).expect("frame");
        let base_state = device_state(&ctx);
        // How many creations the rebuild and its frame make (then go back to the base state).
        let before = ctx.creations();
        renderer.render(changed, &camera(), Submission::Single, false).expect("the rebuilt frame");
        let rebuilt = ctx.creations() - before;
        let changed_state = device_state(&ctx);
        assert!(rebuilt > 2, "{name}: the change rebuilt nothing");
        renderer.render(base, &camera(), Submission::Single, false).expect("back to the base settings");
        for k in 0..rebuilt {
            ctx.fail_at(Some(k));
            let result = renderer.render(changed, &camera(), Submission::Single, false).map(drop);
            ctx.fail_at(None);
            assert_clean_failure(&ctx, result, &[base_state, changed_state], &format!("{name}: failure at creation {k} of {rebuilt}"));
            // The renderer still draws the base frame, pixel for pixel.
            let again = renderer.render(base, &camera(), Submission::Single, true).expect("a frame after the failed rebuild");
            assert_eq!(again.pixels, reference.pixels, "{name}: the frame after a failed rebuild differs");
        }
    }
    assert_eq!((ctx.live_objects(), ctx.allocated_bytes()), (live, bytes), "{name}: the renderer gives everything back");
    assert_no_validation_errors(&ctx.validation);
}

#[test]
fn a_failed_volume_rebuild_leaks_nothing_and_keeps_rendering() {
    let base = settings(&["renderer=raymarch", "volume_resolution=16"]);
    let changed = settings(&["renderer=raymarch", "volume_resolution=24"]);
    check_rebuild("volume", &base, &changed);
}

#[test]
fn a_failed_shadow_map_rebuild_leaks_nothing_and_keeps_rendering() {
    let base = settings(&["shadow_map_size=256"]);
    let changed = settings(&["shadow_map_size=512"]);
    check_rebuild("shadow map", &base, &changed);
}

#[test]
fn a_failed_instance_rebuild_leaks_nothing_and_keeps_rendering() {
    let base = settings(&["instances=1"]);
    let changed = settings(&["instances=4"]);
    check_rebuild("instances", &base, &changed);
}

#[test]
fn a_failed_pool_growth_leaks_nothing_and_keeps_rendering() {
    // A pool far too small for the frame: the first frame overflows it, grows it and renders
    // again. Each attempt starts from a fresh renderer, so every attempt grows.
    let ctx = context();
    let content = content();
    let s = settings(&["ppll_nodes=1", "strand_width=16", "shadows=none", "ambient_occlusion=off"]);
    let size = 256;
    let (live, bytes) = (ctx.live_objects(), ctx.allocated_bytes());
    let (reference, grown) = {
        let mut renderer = build_sized(&ctx, &content, &s, size).expect("renderer");
        let before = ctx.creations();
        let frame = renderer.render(&s, &camera(), Submission::Single, true).expect("frame");
        assert!(frame.ppll.unwrap().grows > 0, "the first frame must grow the pool");
        (frame.pixels, ctx.creations() - before)
    };
    for k in 0..grown {
        let mut renderer = build_sized(&ctx, &content, &s, size).expect("renderer");
        ctx.fail_at(Some(k));
        let result = renderer.render(&s, &camera(), Submission::Single, true).map(drop);
        ctx.fail_at(None);
        // The failure lands before or after the growth: either way the pool stays usable.
        let error = result.expect_err("the injected failure comes back");
        assert!(error.chain().any(|e| e.is::<InjectedFailure>()), "{error:#}");
        assert!(!format!("{error:#}").contains('\n'));
        let again = renderer.render(&s, &camera(), Submission::Single, true).expect("a frame after the failed growth");
        assert_eq!(again.pixels, reference, "creation {k}: the frame after a failed growth differs");
    }
    assert_eq!((ctx.live_objects(), ctx.allocated_bytes()), (live, bytes), "every renderer gave everything back");
    assert_no_validation_errors(&ctx.validation);
}

#[test]
fn the_barrier_tracker_forgets_what_was_dropped() {
    let ctx = context();
    let content = content();
    let base = settings(&["renderer=raymarch", "volume_resolution=16"]);
    let mut renderer = build(&ctx, &content, &base).expect("renderer");
    renderer.render(&base, &camera(), Submission::Single, false).expect("frame");
    let tracked = renderer.tracked_resources();
    for resolution in [20, 24, 28, 32, 16] {
        let s = settings(&["renderer=raymarch", &format!("volume_resolution={resolution}")]);
        renderer.render(&s, &camera(), Submission::Single, false).expect("frame");
    }
    renderer.render(&base, &camera(), Submission::Single, false).expect("frame");
    assert_eq!(renderer.tracked_resources(), tracked, "volumes rebuilt five times leave no stale tracker entries");
    drop(renderer);
    assert_no_validation_errors(&ctx.validation);
}
