//! The strand rasterizer at paper quality: sorted transparency, coverage anti-aliasing, a
//! linked-list pool that never drops fragments, ADSM self-shadows and the k-buffer.

mod common;

use common::*;
use glam::Vec3;
use vkhr::hair::{self, HairStyle};
use vkhr::settings::RenderSettings;

fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
}
fn linear_to_srgb(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.0031308 { c * 12.92 } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 }
}

/// Strands given as polylines with one colour, alpha and thickness 1 each (no tip fade).
fn polyline_style(strands: &[(Vec<Vec3>, Vec3, f32)]) -> HairStyle {
    let mut style = segments_style(&[]);
    let (mut points, mut colors, mut transparency) = (Vec::new(), Vec::new(), Vec::new());
    for (line, color, alpha) in strands {
        style.strand_segments.push(line.len() as u32 - 1);
        points.extend(line.iter().copied());
        colors.extend(std::iter::repeat_n(*color, line.len()));
        transparency.extend(std::iter::repeat_n(1.0 - alpha, line.len()));
    }
    style.thickness = Some(vec![1.0; points.len()]);
    style.colors = Some(colors);
    style.transparency = Some(transparency);
    style.points = points;
    style
}

fn line(from: Vec3, to: Vec3, points: usize) -> Vec<Vec3> {
    (0..points).map(|i| from.lerp(to, i as f32 / (points - 1) as f32)).collect()
}

fn kajiya_kay(color: Vec3, intensity: Vec3, p: f32, t: Vec3, l: Vec3, v: Vec3) -> Vec3 {
    let (ctl, ctv) = (t.dot(l), t.dot(v));
    let (stl, stv) = ((1.0 - ctl * ctl).max(0.0).sqrt(), (1.0 - ctv * ctv).max(0.0).sqrt());
    color * stl + intensity * (ctl * ctv + stl * stv).max(0.0).powf(p)
}

fn settings(assignments: &[&str]) -> RenderSettings {
    let mut s = RenderSettings::default();
    for a in assignments {
        s.apply(a).unwrap();
    }
    s
}

#[test]
fn crossing_strands_blend_back_to_front_in_both_depth_orders() {
    let red = (Vec3::new(0.9, 0.2, 0.1), 0.6);
    let blue = (Vec3::new(0.1, 0.3, 0.9), 0.35);
    let s = settings(&[
        "shadows=none", "hair_alpha=1", "strand_width=5", "camera_yaw=0", "camera_pitch=0",
        "light_direction=0.3,0.8,0.5", "light_intensity=0.5,0.5,0.5", "specular_exponent=20",
    ]);
    let light = Vec3::from(s.light_direction).normalize();
    let intensity = Vec3::from(s.light_intensity);
    let bg = Vec3::from(s.background).map(srgb_to_linear);
    for red_in_front in [true, false] {
        let (z_red, z_blue) = if red_in_front { (1.0, -1.0) } else { (-1.0, 1.0) };
        // Red along x, blue along y; seen straight on, both cross at the view's centre.
        let style = polyline_style(&[
            (line(Vec3::new(-3.0, 0.0, z_red), Vec3::new(3.0, 0.0, z_red), 7), red.0, red.1),
            (line(Vec3::new(0.0, -3.0, z_blue), Vec3::new(0.0, 3.0, z_blue), 7), blue.0, blue.1),
        ]);
        // Odd sizes put the centre of the view on a pixel centre.
        let r = render(&style, &s, 161, 121);
        let eye = r.camera.eye;
        let shade = |(color, _): (Vec3, f32), t: Vec3, p: Vec3| {
            kajiya_kay(color.map(srgb_to_linear), intensity, 20.0, t, light, (p - eye).normalize())
        };
        let c_red = shade(red, Vec3::X, Vec3::new(0.0, 0.0, z_red));
        let c_blue = shade(blue, Vec3::Y, Vec3::new(0.0, 0.0, z_blue));
        let over = |c: Vec3, a: f32, below: Vec3| c * a + below * (1.0 - a);
        let expected = if red_in_front {
            over(c_red, red.1, over(c_blue, blue.1, bg))
        } else {
            over(c_blue, blue.1, over(c_red, red.1, bg))
        };
        let got = r.pixel(80, 60);
        for c in 0..3 {
            let want = linear_to_srgb(expected[c]) * 255.0;
            assert!(
                (got[c] as f32 - want).abs() <= 3.0,
                "red in front: {red_in_front}, channel {c}: GPU {} vs analytic {want:.1}",
                got[c]
            );
        }
        let ppll = r.output.ppll.unwrap();
        assert_eq!(ppll.dropped, 0);
    }
}

/// Average each 4x4 block in linear light.
fn downsample4(pixels: &[u8], width: u32, height: u32) -> Vec<u8> {
    let (w, h) = (width / 4, height / 4);
    let mut out = Vec::with_capacity((w * h * 4) as usize);
    for y in 0..h {
        for x in 0..w {
            for c in 0..4 {
                let mut sum = 0.0;
                for dy in 0..4 {
                    for dx in 0..4 {
                        let i = (((y * 4 + dy) * width + x * 4 + dx) * 4 + c) as usize;
                        let v = pixels[i] as f32 / 255.0;
                        sum += if c < 3 { srgb_to_linear(v) } else { v };
                    }
                }
                let mean = sum / 16.0;
                let v = if c < 3 { linear_to_srgb(mean) } else { mean };
                out.push((v * 255.0).round() as u8);
            }
        }
    }
    out
}

#[test]
fn antialiasing_is_closer_to_a_supersampled_render_than_aliased_lines() {
    // A fan of thin strands at many angles.
    let strands: Vec<_> = (0..24)
        .map(|i| {
            let a = i as f32 / 24.0 * std::f32::consts::PI;
            let d = Vec3::new(a.cos(), a.sin(), 0.0);
            let c = Vec3::new(0.8, 0.6 + 0.01 * i as f32, 0.3);
            (line(-d * 4.0 + Vec3::Z * (i as f32 * 0.01), d * 4.0, 9), c, 1.0)
        })
        .collect();
    let style = polyline_style(&strands);
    let base = ["shadows=none", "hair_alpha=1", "camera_pitch=0", "camera_yaw=0"];
    let with = |extra: &[&str]| settings(&[&base[..], extra].concat());
    let (w, h) = (120, 90);
    let aa = render(&style, &with(&["antialiasing=on", "strand_width=1"]), w, h);
    let aliased = render(&style, &with(&["antialiasing=off", "strand_width=1"]), w, h);
    let reference = render(&style, &with(&["antialiasing=off", "strand_width=4"]), w * 4, h * 4);
    let reference = downsample4(&reference.pixels, w * 4, h * 4);
    let (e_aa, e_aliased) = (mae(&aa.pixels, &reference), mae(&aliased.pixels, &reference));
    assert!(e_aa < 0.75 * e_aliased, "MAE with AA {e_aa:.3}, without {e_aliased:.3}");
}

#[test]
fn a_tiny_pool_grows_drops_nothing_and_matches_the_default() {
    let (style, _) = hair::load("builtin:straight").unwrap();
    let default = settings(&[]);
    let tiny = settings(&["ppll_nodes=16"]);
    let r = render_many(&style, std::slice::from_ref(&default), 200, 120, None).pop().unwrap();
    let t = render_many(&style, &[tiny], 200, 120, None).pop().unwrap();
    let (pd, pt) = (r.output.ppll.unwrap(), t.output.ppll.unwrap());
    assert!(pt.grows >= 1, "the tiny pool never grew: {pt:?}");
    assert_eq!(pt.dropped, 0);
    assert_eq!(pd.dropped, 0);
    assert!(pt.capacity >= pt.fragments && pd.capacity >= pd.fragments);
    assert_eq!(pt.fragments, pd.fragments);
    assert!(t.pixels == r.pixels, "the grown pool renders a different image");
    // The automatic estimate is within a factor of two of the real need.
    let ratio = pd.capacity as f64 / pd.fragments as f64;
    assert!((1.0..2.0).contains(&ratio) || pd.grows > 0, "estimate {ratio:.2}x the need: {pd:?}");
}

#[test]
fn a_pool_beyond_one_storage_binding_still_works() {
    let (style, _) = hair::load("builtin:curly").unwrap();
    let ctx = context();
    let limit = ctx.properties.limits.max_storage_buffer_range as u64;
    drop(ctx);
    // More nodes than one storage buffer binding could address (the pool's chunks before its
    // nodes became an image): thousands of rows of the node image.
    let nodes = (limit / vkhr::render::ppll::NODE_BYTES) * 3 / 2;
    let big = settings(&[&format!("ppll_nodes={nodes}")]);
    let b = render(&style, &big, 160, 90);
    let d = render(&style, &settings(&[]), 160, 90);
    let pb = b.output.ppll.unwrap();
    assert!(pb.capacity * vkhr::render::ppll::NODE_BYTES > limit, "{pb:?}");
    assert_eq!(pb.dropped, 0);
    assert!(b.pixels == d.pixels);
}

#[test]
fn the_pool_shrinks_when_the_need_stays_low() {
    let (style, _) = hair::load("builtin:curly").unwrap();
    let s = settings(&["ppll_nodes=4000000"]);
    let frames: Vec<_> = std::iter::repeat_n(s, 10).collect();
    let r = render_many(&style, &frames, 96, 54, None);
    let first = r[0].output.ppll.unwrap();
    let last = r.last().unwrap().output.ppll.unwrap();
    assert!(last.shrinks >= 1 && last.capacity < first.capacity, "{first:?} -> {last:?}");
    assert!(last.capacity >= last.fragments);
    assert!(r[0].pixels == r.last().unwrap().pixels);
}

/// Mean sRGB luminance of the pixels around the projections of `points`.
fn mean_luminance(r: &Rendered, points: &[Vec3], bg: [u8; 3]) -> f32 {
    let (mut sum, mut n) = (0.0, 0);
    for &p in points {
        let s = r.camera.project(p, r.width, r.height).unwrap();
        let (x, y) = (s.x.floor() as i64, s.y.floor() as i64);
        for yy in y - 1..=y + 1 {
            let px = r.pixel(x as u32, yy as u32);
            if px[..3] != bg {
                sum += 0.2126 * px[0] as f32 + 0.7152 * px[1] as f32 + 0.0722 * px[2] as f32;
                n += 1;
            }
        }
    }
    assert!(n > 0);
    sum / n as f32
}

#[test]
fn strands_in_the_shadow_of_others_are_darker_only_with_shadows_on() {
    let color = Vec3::new(0.8, 0.7, 0.5);
    // The light is straight above; a layer of strands covers the left half of the lower one.
    let mut strands: Vec<_> = (0..41)
        .map(|i| {
            let z = -0.4 + 0.02 * i as f32;
            (line(Vec3::new(-3.0, 1.0, z), Vec3::new(-0.2, 1.0, z), 29), color, 1.0)
        })
        .collect();
    strands.push((line(Vec3::new(-3.0, 0.0, 0.0), Vec3::new(3.0, 0.0, 0.0), 61), color, 1.0));
    let style = polyline_style(&strands);
    let common = ["light_direction=0,1,0", "camera_yaw=0", "camera_pitch=0", "strand_width=3", "hair_alpha=0.8"];
    let on = settings(&[&common[..], &["shadows=adsm"]].concat());
    let off = settings(&[&common[..], &["shadows=none"]].concat());
    let r = render_many(&style, &[on.clone(), off], 240, 180, None);
    let bg = background_u8(&on);
    let left: Vec<Vec3> = (0..8).map(|i| Vec3::new(-2.6 + 0.25 * i as f32, 0.0, 0.0)).collect();
    let right: Vec<Vec3> = left.iter().map(|p| Vec3::new(-p.x, 0.0, 0.0)).collect();
    let (on_left, on_right) = (mean_luminance(&r[0], &left, bg), mean_luminance(&r[0], &right, bg));
    let (off_left, off_right) = (mean_luminance(&r[1], &left, bg), mean_luminance(&r[1], &right, bg));
    assert!(on_left < 0.8 * on_right, "shadowed {on_left:.1} vs lit {on_right:.1}");
    assert!((off_left - off_right).abs() < 0.02 * off_right, "without shadows {off_left:.1} vs {off_right:.1}");
    assert!((on_right - off_right).abs() < 0.03 * off_right, "the lit half changed: {on_right:.1} vs {off_right:.1}");
}

#[test]
fn larger_k_buffers_change_dense_regions_and_converge() {
    let (style, _) = hair::load("builtin:straight").unwrap();
    // Every strand (the level of detail keeps 16 layers, so k ≥ 16 would sort them all).
    let ks: Vec<_> = [1, 4, 16, 32, 64].iter().map(|k| settings(&[&format!("k_buffer={k}"), "hair_alpha=0.35", "strand_lod=off"])).collect();
    let r = render_many(&style, &ks, 160, 90, None);
    let d = |a: usize| mae(&r[a].pixels, &r[4].pixels);
    let (d1, d4, d16, d32) = (d(0), d(1), d(2), d(3));
    eprintln!("MAE against k = 64: k1 {d1:.4}, k4 {d4:.4}, k16 {d16:.4}, k32 {d32:.4}");
    assert!(d1 > 0.0, "k = 1 and k = 64 render the same image");
    assert!(d1 > d4 && d4 > d16 && d16 > d32, "no convergence: {d1:.4}, {d4:.4}, {d16:.4}, {d32:.4}");
    assert!(d32 < 0.7 * d1, "k = 32 is not close to k = 64: {d32:.4} vs {d1:.4}");
}

#[test]
fn a_renderer_that_changes_k_resolves_as_a_fresh_one_does() {
    // The resolve is specialized for k: one renderer moved from k = 4 to 32 and back must
    // draw what a renderer built for each k draws.
    let (style, _) = hair::load("builtin:straight").unwrap();
    let k = |k: u32| settings(&[&format!("k_buffer={k}"), "hair_alpha=0.35", "strand_lod=off"]);
    let switched = render_many(&style, &[k(4), k(32), k(4)], 160, 90, None);
    let fresh = render_many(&style, &[k(32)], 160, 90, None).pop().unwrap();
    assert!(switched[0].pixels != switched[1].pixels, "k = 4 and k = 32 render the same image");
    assert!(switched[1].pixels == fresh.pixels, "k = 32 after k = 4 differs from a fresh renderer's (MAE {:.4})", mae(&switched[1].pixels, &fresh.pixels));
    assert!(switched[0].pixels == switched[2].pixels, "back at k = 4 the image changed (MAE {:.4})", mae(&switched[0].pixels, &switched[2].pixels));
}

#[test]
fn the_first_pool_follows_what_the_renderer_draws_far_away() {
    let (style, _) = hair::load("builtin:straight").unwrap();
    // Far away the hybrid raymarches: one fragment per covered pixel, not the strands'. Two
    // copies, so that the frame sorts through the list (one copy alone skips it).
    for renderer in ["hybrid", "raymarch"] {
        let s = settings(&[&format!("renderer={renderer}"), "instances=2"]);
        let far = render_many(&style, std::slice::from_ref(&s), 640, 360, Some(200.0)).pop().unwrap();
        let p = far.output.ppll.unwrap();
        eprintln!("{renderer} at 200 radii: {p:?}");
        assert_eq!(p.grows, 0, "{p:?}");
        // The smallest pool (65,536 nodes, 16 rows of the node image); the strands'
        // estimate would be 100,000 segments x 2 fragments, a node per pixel 230,400.
        assert!(p.capacity <= 2 * 65_536, "{renderer}: {p:?}");
    }
    // Close up the raymarcher's estimate (its bounding sphere's pixels per copy) still holds
    // the frame.
    let s = settings(&["renderer=raymarch", "instances=2"]);
    let near = render_many(&style, &[s], 320, 180, Some(1.5)).pop().unwrap();
    let p = near.output.ppll.unwrap();
    assert!(p.grows == 0 && p.fragments > 10_000 && p.capacity >= p.fragments, "{p:?}");
}

/// A crowd's first pool holds every rasterized copy's fragments: it was sized for one copy,
/// so the first frame overflowed it, grew it and rendered again.
#[test]
fn a_crowds_first_pool_holds_every_copy() {
    let (style, _) = hair::load("builtin:straight").unwrap();
    // 25: more than the estimate projects one by one (it samples every other copy).
    for copies in [4, 9, 25] {
        let s = settings(&[&format!("instances={copies}")]);
        let f = render_many(&style, std::slice::from_ref(&s), 320, 180, None).pop().unwrap();
        let p = f.output.ppll.unwrap();
        let raster = f.output.lod.raster_instances;
        eprintln!("{copies} copies ({raster} rasterized): {p:?}");
        assert_eq!(raster, copies, "every copy is drawn as strands");
        assert_eq!(p.grows, 0, "{copies} copies: the first pool was too small: {p:?}");
        assert!(p.capacity >= p.nodes && p.capacity < 3 * p.nodes, "{copies} copies: {p:?}");
    }
}

/// The resolve walks only the pixels the hair can reach (`screen_rect.rs`): the projected
/// volume grid widened by the strands' half width. A wide strand reaches far past its grid (a
/// flat strand's grid is a voxel thick), so both its edges must still be drawn, and nothing
/// beyond them (CPU projection of its centre line).
#[test]
fn a_wide_strand_is_resolved_out_to_both_edges() {
    let (a, b) = (Vec3::new(-1.0, 0.0, 0.0), Vec3::new(1.0, 0.0, 0.0));
    let style = polyline_style(&[(line(a, b, 9), Vec3::new(0.9, 0.8, 0.2), 1.0)]);
    let width = 15.0;
    let s = settings(&["strand_width=15", "shadows=none"]);
    let r = render(&style, &s, 192, 108);
    let bg = background_u8(&s);
    let (pa, pb) = (r.camera.project(a, r.width, r.height).unwrap(), r.camera.project(b, r.width, r.height).unwrap());
    let along = (pb - pa).truncate().normalize();
    let across = glam::Vec2::new(-along.y, along.x);
    let mut checked = 0;
    for t in [0.3f32, 0.5, 0.7] {
        let centre = pa.truncate().lerp(pb.truncate(), t);
        for side in [-1.0f32, 1.0] {
            let at = |d: f32| {
                let p = centre + across * side * d;
                r.pixel(p.x.floor() as u32, p.y.floor() as u32)
            };
            let inside = at(0.5 * width - 1.5);
            let outside = at(0.5 * width + 3.0);
            assert!(inside[..3] != bg, "t {t}, side {side}: the strand's edge is missing: {inside:?}");
            assert!(outside[..3] == bg, "t {t}, side {side}: hair beyond the strand's width: {outside:?}");
            checked += 1;
        }
    }
    assert_eq!(checked, 6);
}
