//! The vertex light cache (render/vertex_light.rs): a frame whose light changed lights each
//! rasterized copy's vertices and stores them in the copy's slot; a static frame, or one whose
//! camera only moved around the hair, reads them back and draws what a renderer that lit them
//! afresh draws.

mod common;

use common::*;
use vkhr::hair::procedural;
use vkhr::render::vertex_light::LightCache;
use vkhr::settings::RenderSettings;

fn settings(assignments: &[&str]) -> RenderSettings {
    RenderSettings::from_assignments(assignments.iter().copied()).unwrap_or_else(|e| panic!("{assignments:?}: {e}"))
}

fn cache(r: &Rendered) -> LightCache {
    assert_eq!(r.output.lod.vertex_light.len(), 1, "one style");
    r.output.lod.vertex_light[0]
}

/// What each rasterized copy did with its slot.
fn copies(r: &Rendered) -> &[LightCache] {
    assert_eq!(r.output.lod.copy_vertex_light.len(), 1, "one style");
    &r.output.lod.copy_vertex_light[0]
}

const SIZE: u32 = 96;

#[test]
fn a_static_frame_reads_back_the_light_the_frame_before_stored() {
    let style = procedural::generate("curly").unwrap();
    for extra in [&[][..], &["instances=3"][..], &["shadows=volume"][..]] {
        let s = settings(extra);
        let frames = render_many(&style, &[s.clone(), s.clone(), s], SIZE, SIZE, None);
        assert_eq!(cache(&frames[0]), LightCache::Store, "{extra:?}: the first frame lights and stores");
        assert_eq!(cache(&frames[1]), LightCache::Read, "{extra:?}: a static frame reads");
        assert_eq!(cache(&frames[2]), LightCache::Read, "{extra:?}");
        let rasterized = frames[0].output.lod.raster_instances as usize;
        assert_eq!(copies(&frames[0]), vec![LightCache::Store; rasterized], "{extra:?}: every copy stores");
        assert_eq!(copies(&frames[2]), vec![LightCache::Read; rasterized], "{extra:?}: every copy reads");
        assert!(frames[0].count_not(background_u8(&RenderSettings::default())) > 500, "{extra:?}: the hair is drawn");
        assert_eq!(frames[0].pixels, frames[1].pixels, "{extra:?}: the light read back changed the image");
        assert_eq!(frames[1].pixels, frames[2].pixels, "{extra:?}");
    }
}

#[test]
fn a_new_light_or_shadow_setting_is_lit_afresh() {
    let style = procedural::generate("curly").unwrap();
    let base = settings(&[]);
    for change in ["light_direction=-1,2,0", "shadow_kernel=5", "ao_radius=0.2", "ambient_occlusion=off", "hair_alpha=0.3"] {
        let changed = settings(&[change]);
        let frames = render_many(&style, &[base.clone(), base.clone(), changed.clone(), changed.clone()], SIZE, SIZE, None);
        assert_eq!(cache(&frames[1]), LightCache::Read, "{change}");
        assert_eq!(cache(&frames[2]), LightCache::Store, "{change}: the changed light is lit again");
        assert_eq!(cache(&frames[3]), LightCache::Read, "{change}");
        assert_ne!(frames[1].pixels, frames[2].pixels, "{change} changes the image");
        // What a renderer that never held the old light draws.
        let fresh = render_many(&style, &[changed], SIZE, SIZE, None);
        assert_eq!(frames[2].pixels, fresh[0].pixels, "{change}: the frame that relit");
        assert_eq!(frames[3].pixels, fresh[0].pixels, "{change}: the frame that read the new light back");
    }
}

#[test]
fn an_orbiting_camera_reads_the_light_and_draws_what_a_fresh_renderer_does() {
    let style = procedural::generate("curly").unwrap();
    // Shadows from the map alone (no volume lighting, which a moving camera relights) and
    // every strand, so that the map is not redrawn either: nothing the light reads changes.
    // Three copies on a grid, lit from the side along its rows, shadow one another: each
    // copy's slot holds its own light.
    for extra in ["instances=1", "instances=3"] {
        let at = |yaw: &str| settings(&["ambient_occlusion=off", "strand_lod=off", extra, "light_direction=1,0.3,0", &format!("camera_yaw={yaw}")]);
        let frames = render_many(&style, &[at("150"), at("60"), at("300")], SIZE, SIZE, None);
        for (i, yaw) in [(1, "60"), (2, "300")] {
            let rasterized = frames[i].output.lod.raster_instances as usize;
            assert_eq!(copies(&frames[i]), vec![LightCache::Read; rasterized], "{extra} yaw {yaw}: the light does not depend on the view");
            let fresh = render_many(&style, &[at(yaw)], SIZE, SIZE, None);
            assert_eq!(cache(&fresh[0]), LightCache::Store);
            assert_eq!(frames[i].pixels, fresh[0].pixels, "{extra} yaw {yaw}: the light read back is not what lighting it afresh gives");
        }
        assert_ne!(frames[1].pixels, frames[2].pixels, "{extra}: the views differ");
    }
}

#[test]
fn moving_hair_and_light_marched_per_vertex_are_lit_every_frame() {
    let style = procedural::generate("curly").unwrap();
    for change in ["animate=on", "transmittance_cache=off", "strand_rasterizer=lines"] {
        let s = settings(&[change]);
        let frames = render_many(&style, &[s.clone(), s], SIZE, SIZE, None);
        for (i, f) in frames.iter().enumerate() {
            assert_eq!(cache(f), LightCache::Off, "{change}: frame {i}");
        }
    }
}
