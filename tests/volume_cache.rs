//! The volume is voxelized only when the hair or the grid changed, and its lighting caches
//! recomputed only when what they read changed; a static frame runs neither pass and is the
//! same image.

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
