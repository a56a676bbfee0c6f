//! Each shadow model's term alone (`shading=shadows`: white × visibility) against the
//! reference's transmittance rays through the same strands, on real hair (the TressFX ponytail):
//! ADSM with the occluder density derived from the strands, volume shadows on the strands,
//! and the raymarcher's.

mod common;

use common::*;
use vkhr::bench::{measure, references};
use vkhr::settings::RenderSettings;

const SIZE: (u32, u32) = (192, 108);

fn settings(assignments: &[&str]) -> RenderSettings {
    let mut s = RenderSettings::default();
    for a in ["shading=shadows"].iter().chain(assignments) {
        s.apply(a).unwrap_or_else(|e| panic!("{a}: {e}"));
    }
    s
}

/// Mean of the brightest tenth of `image`'s pixels inside `mask` (sRGB red channel, 0..1).
fn brightest_tenth(image: &[u8], mask: &[bool]) -> f64 {
    let mut values: Vec<u8> = image.chunks_exact(4).zip(mask).filter(|(_, &m)| m).map(|(p, _)| p[0]).collect();
    values.sort_unstable();
    let top = &values[values.len() * 9 / 10..];
    top.iter().map(|&v| v as f64 / 255.0).sum::<f64>() / top.len().max(1) as f64
}

#[test]
fn every_shadow_model_is_close_to_the_reference_transmittance() {
    let path = shared_assets().join("ponytail/ponytail.tfxproj");
    let content = vkhr::input::load_input(path.to_str().unwrap()).expect("ponytail").prepare();
    let ctx = context();
    let (w, h) = SIZE;
    let cache = std::env::temp_dir().join(format!("vkhr-shadow-term-{}", std::process::id()));
    let base = settings(&[]);
    let camera = measure::camera(&content, &base, 2.0, w, h);
    let reference = references::get(&cache, &content, &base, &camera, w, h, 64).expect("reference");
    let _ = std::fs::remove_dir_all(&cache);
    let noise = reference.figures.noise_flip;
    let hair_flip = |assignments: &[&str]| {
        let s = settings(assignments);
        let m = measure::measure(&ctx, &content, &s, &camera, w, h, 0, 1).expect("render");
        let flip = vkhr::metrics::mean_flip_masked(&reference.srgb, &m.image, w, h, &reference.hair_mask);
        let bright = brightest_tenth(&m.image, &reference.hair_mask);
        eprintln!("{assignments:?}: FLIP inside the hair {flip:.4}, brightest tenth {bright:.3}");
        (flip, bright)
    };
    let (adsm, adsm_bright) = hair_flip(&["renderer=raster", "shadows=adsm"]);
    let (constant, _) = hair_flip(&["renderer=raster", "shadows=adsm", "shadow_density=2"]);
    let (volume, _) = hair_flip(&["renderer=raster", "shadows=volume"]);
    let (raymarched, _) = hair_flip(&["renderer=raymarch"]);
    let truth_bright = brightest_tenth(&reference.srgb, &reference.hair_mask);
    eprintln!("reference: noise FLIP {noise:.4}, brightest tenth {truth_bright:.3}");
    assert!(noise < 0.05, "reference noise {noise}");
    // The reference program's constant (2 strands per radius of depth) barely shadows dense
    // hair; the density derived from the strands is what makes ADSM a model of them.
    assert!(adsm < 0.7 * constant, "derived ADSM {adsm} against the constant's {constant}");
    // Measured at this size (192x108, 64 samples): ADSM 0.184, volume 0.287, raymarch 0.264
    // (0.271 before the march's density gradient became the trilinear interpolant's own), the
    // constant 0.666. ADSM was 0.285 while the shadow map drew every strand two texels
    // wide in pixel mode: here a strand is about seven (its pixel is 6.7 times a 1280x720
    // one), so most light fell through the gaps between the map's lines; volume and raymarch
    // were 0.386 and 0.433 while the volume's march skipped 1 + w/2 voxels instead of taking
    // out the strand's own share. The bounds leave about 12% for driver and sampling
    // differences.
    for (name, flip, bound) in [("adsm", adsm, 0.20), ("volume", volume, 0.31), ("raymarch", raymarched, 0.31)] {
        assert!(flip < bound, "{name}: FLIP inside the hair {flip} (bound {bound})");
    }
    // No acne: the lit side is as bright as the reference's (no strand counted in front of
    // its own surface).
    assert!(adsm_bright > 0.9 * truth_bright, "ADSM's brightest tenth {adsm_bright} against {truth_bright}");
    assert_no_validation_errors(&ctx.validation);
}

/// ADSM passes as much light as the reference's transmittance rays near and far: in pixel
/// mode a strand's world width grows with its distance, and so must its line in the shadow
/// map (a fixed width let through 45% too much light at 8 radii on a 1280x720 view and 14%
/// too little at 2). At 640x360 a pixel at 2 and 4 radii is as wide as a 1280x720 one at 4
/// and 8.
#[test]
fn adsm_passes_the_references_light_near_and_far() {
    let path = shared_assets().join("ponytail/ponytail.tfxproj");
    let content = vkhr::input::load_input(path.to_str().unwrap()).expect("ponytail").prepare();
    let ctx = context();
    let (w, h) = (640, 360);
    let cache = std::env::temp_dir().join(format!("vkhr-adsm-light-{}", std::process::id()));
    let s = settings(&["renderer=raster", "shadows=adsm"]);
    for distance in [2.0, 4.0] {
        let camera = measure::camera(&content, &s, distance, w, h);
        let reference = references::get(&cache, &content, &s, &camera, w, h, 32).expect("reference");
        let m = measure::measure(&ctx, &content, &s, &camera, w, h, 0, 1).expect("render");
        let (truth, adsm) = (mean_linear_red(&reference.srgb, &reference.hair_mask), mean_linear_red(&m.image, &reference.hair_mask));
        let flip = vkhr::metrics::mean_flip_masked(&reference.srgb, &m.image, w, h, &reference.hair_mask);
        eprintln!("{distance} radii: mean light inside the hair, reference {truth:.4}, ADSM {adsm:.4} ({:+.1}%), FLIP {flip:.4}", 100.0 * (adsm / truth - 1.0));
        assert!((adsm / truth - 1.0).abs() < 0.15, "{distance} radii: ADSM passes {adsm:.4} of light where the reference passes {truth:.4}");
    }
    let _ = std::fs::remove_dir_all(&cache);
    assert_no_validation_errors(&ctx.validation);
}
