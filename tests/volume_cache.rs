//! The volume is voxelized only when the hair or the grid changed, its lighting caches
//! recomputed and the shadow map drawn only when what they read changed; a static frame runs
//! none of those passes and is the same image.

mod common;

use common::*;
use vkhr::hair::procedural;
use vkhr::settings::RenderSettings;

fn settings(assignments: &[&str]) -> RenderSettings {
    let mut s = RenderSettings::default();
    for a in assignments {
        s.apply(a).unwrap_or_else(|e| panic!("{a}: {e}"));
    }
    s
}

fn ran(r: &Rendered, pass: &str) -> bool {
    r.output.passes.iter().any(|(name, _)| *name == pass)
}

#[test]
fn a_static_frame_reuses_the_volume_and_its_lighting() {
    let style = procedural::generate("curly").unwrap();
    for renderer in ["raymarch", "raster"] {
        let base = settings(&[&format!("renderer={renderer}"), "shadows=volume"]);
        let mut moved_light = base.clone();
        moved_light.apply("light_direction=-1,2,0").unwrap();
        let mut half = base.clone();
        half.apply("strand_ratio=0.5").unwrap();
        let frames = render_many(&style, &[base.clone(), base.clone(), moved_light, half.clone(), half], 64, 64, None);
        let volume = |i: usize| frames[i].output.volume.expect("volume stats");
        // First frame builds both; the same frame again builds neither and looks the same.
        assert!(volume(0).rebuilt && volume(0).relit && ran(&frames[0], "voxelize") && ran(&frames[0], "transmittance"));
        assert!(!volume(1).rebuilt && !volume(1).relit, "{renderer}: a static frame rebuilt the volume");
        assert!(!ran(&frames[1], "voxelize") && !ran(&frames[1], "transmittance"), "{renderer}: {:?}", frames[1].output.passes);
        assert_eq!(frames[0].pixels, frames[1].pixels, "{renderer}: the reused volume changed the image");
        // A new light relights the same volume; a new strand subset revoxelizes it.
        assert!(!volume(2).rebuilt && volume(2).relit, "{renderer}: moving the light");
        assert_ne!(frames[1].pixels, frames[2].pixels);
        assert!(volume(3).rebuilt && volume(3).relit, "{renderer}: a new strand ratio");
        assert!(!volume(4).rebuilt && !volume(4).relit);
        assert_eq!(frames[3].pixels, frames[4].pixels);
    }
}

#[test]
fn moving_hair_is_voxelized_every_frame() {
    let style = procedural::generate("curly").unwrap();
    let s = settings(&["renderer=raymarch", "animate=on"]);
    let frames = render_many(&style, &[s.clone(), s.clone(), s], 48, 48, None);
    for (i, f) in frames.iter().enumerate() {
        assert!(f.output.volume.unwrap().rebuilt && ran(f, "voxelize"), "frame {i}");
    }
}

/// The build writes only the bricks the strands touch and clears the rest: a volume rebuilt
/// for a small subset of the strands on a renderer that held all of them renders exactly as a
/// fresh one (nothing of the first build stays), on both paths that read it.
#[test]
fn a_rebuilt_volume_keeps_nothing_of_the_previous_build() {
    let style = procedural::generate("curly").unwrap();
    for renderer in ["raymarch", "raster"] {
        let all = settings(&[&format!("renderer={renderer}"), "shadows=volume"]);
        let mut few = all.clone();
        few.apply("strand_ratio=0.02").unwrap();
        let after = render_many(&style, &[all, few.clone()], 64, 64, None);
        assert!(after[1].output.volume.unwrap().rebuilt);
        let fresh = render_many(&style, &[few], 64, 64, None);
        let differ = |a: &[u8], b: &[u8]| a.iter().zip(b).filter(|(x, y)| x != y).count();
        assert!(differ(&after[0].pixels, &after[1].pixels) > 100, "{renderer}: the subset looks like the whole");
        let stale = differ(&after[1].pixels, &fresh[0].pixels);
        assert_eq!(stale, 0, "{renderer}: the rebuilt volume kept part of the first build ({stale} bytes differ)");
    }
}

#[test]
fn a_static_frame_keeps_the_shadow_map() {
    let style = procedural::generate("curly").unwrap();
    // Every strand (no level of detail): a new light changes only the uniforms the map
    // is drawn with, a new strand ratio only the strands.
    let base = settings(&["shadows=adsm", "strand_lod=off"]);
    let light = settings(&["shadows=adsm", "strand_lod=off", "light_direction=-1,2,0"]);
    let half = settings(&["shadows=adsm", "strand_lod=off", "strand_ratio=0.5"]);
    let orbit = settings(&["shadows=adsm", "strand_lod=off", "camera_yaw=50", "camera_pitch=-20"]);
    let list = [base.clone(), base.clone(), light.clone(), light, half.clone(), half, base, orbit.clone()];
    let f = render_many(&style, &list, 64, 64, None);
    let drew: Vec<bool> = f.iter().map(|r| ran(r, "shadow_map")).collect();
    // Drawn when the light or the strands drawn change, kept otherwise (the camera moving
    // around the hair, too: the map does not depend on it).
    assert_eq!(drew, [true, false, true, false, true, false, true, false], "frames that drew the shadow map");
    assert_eq!(f[0].pixels, f[1].pixels, "the kept map changed the image");
    assert_ne!(f[1].pixels, f[2].pixels, "a new light");
    assert_eq!(f[2].pixels, f[3].pixels);
    assert_eq!(f[4].pixels, f[5].pixels);
    // Back to the first settings: drawn again, the first image.
    assert_eq!(f[0].pixels, f[6].pixels);
    // The orbit with the kept map is what a renderer drawing it afresh shows.
    assert_ne!(f[6].pixels, f[7].pixels, "the orbit moved nothing");
    let fresh = render_many(&style, &[orbit], 64, 64, None);
    assert_eq!(f[7].pixels, fresh[0].pixels, "the kept map is not the orbit's");
    // Moving hair is drawn every frame.
    let moving = settings(&["shadows=adsm", "animate=on"]);
    let m = render_many(&style, &[moving.clone(), moving.clone(), moving], 64, 64, None);
    assert!(m.iter().all(|r| ran(r, "shadow_map")), "moving hair kept its shadow map");
}
