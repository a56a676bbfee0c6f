//! Strand widths: in `pixels` mode a strand is as wide on screen near and far; in `world` mode
//! it is its thickness × `thickness_scale` projected at its depth, so its coverage summed
//! across a row of pixels is thickness · height / (2 · depth · tan(fov / 2)).

mod common;

use common::*;
use glam::Vec3;
use vkhr::hair::prepare::prepare;
use vkhr::render::camera::Camera;
use vkhr::render::{Renderer, Submission};
use vkhr::settings::RenderSettings;

const SIZE: u32 = 96;
const THICKNESS: f32 = 0.02;

/// One vertical white strand through the origin, seen from `distance` on +Z; returns the
/// summed linear coverage across the middle row (background black, opacity 1, no shadows or AO).
fn row_coverage(distance: f32, extra: &[&str]) -> f32 {
    let mut style = segments_style(&[(Vec3::new(0.0, -3.0, 0.0), Vec3::new(0.0, 3.0, 0.0), Vec3::ONE)]);
    style.thickness = Some(vec![THICKNESS; 2]);
    let prepared = prepare(&style);
    let mut settings = RenderSettings::default();
    for a in ["background=0,0,0", "hair_alpha=1", "shading=ao", "ambient_occlusion=off", "shadows=none"].iter().chain(extra) {
        settings.apply(a).unwrap();
    }
    let camera = Camera { eye: Vec3::new(0.0, 0.0, distance), target: Vec3::ZERO, up: Vec3::Y, fov_y: 0.8, aspect: 1.0, near: 0.05, far: 100.0 };
    let ctx = context();
    let mut renderer = Renderer::new(ctx.clone(), &prepared, &style.shading, &settings, &camera, SIZE, SIZE).expect("renderer");
    let out = renderer.render(&settings, &camera, Submission::PerPass, true).expect("frame");
    drop(renderer);
    assert_no_validation_errors(&ctx.validation);
    let pixels = out.pixels.unwrap();
    let y = SIZE / 2 + 3;
    (0..SIZE).map(|x| vkhr::shading::srgb_to_linear(pixels[((y * SIZE + x) * 4) as usize] as f32 / 255.0)).sum()
}

fn expected_pixels(thickness: f32, distance: f32) -> f32 {
    thickness * SIZE as f32 / (2.0 * distance * (0.8f32 * 0.5).tan())
}

#[test]
fn world_widths_follow_the_projected_thickness_and_pixel_widths_do_not() {
    for (distance, scale) in [(2.0, 10.0), (4.0, 10.0), (4.0, 2.5), (8.0, 2.0)] {
        let got = row_coverage(distance, &["width_mode=world", &format!("thickness_scale={scale}")]);
        let want = expected_pixels(THICKNESS * scale, distance);
        assert!((got - want).abs() < 0.05 + 0.05 * want, "distance {distance}, scale {scale}: {got:.3} px of coverage, expected {want:.3}");
    }
    // Pixel mode: 1.5 pixels at every distance.
    for distance in [2.0, 8.0] {
        let got = row_coverage(distance, &["strand_width=1.5"]);
        assert!((got - 1.5).abs() < 0.1, "pixel mode at {distance}: {got:.3}");
    }
}
