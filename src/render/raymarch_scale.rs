//! How many rays the raymarcher casts (`raymarch_resolution`), per raymarched copy. The volume
//! holds about a voxel per two pixels of the hair on screen, and closer than about three radii
//! its resolution is capped, so a voxel covers several pixels: one ray per pixel then samples
//! the volume more finely than it varies. Such a copy can cast one ray per `COARSE_SCALE`²
//! pixels. Where it is raymarched alone (nothing to sort: the direct path) the rays go into a
//! smaller target, which the composite upsamples bilinearly (shaders/composite/composite.comp).
//! Against the reference renderer at 1280x720 (`vkhr bench --preset rays`), where `auto`
//! marches coarse FLIP inside the hair moved by at most +0.0014 for a quarter of the rays;
//! forced coarse where a voxel covers under two pixels, by up to +0.0022 (README "Measured: the
//! coarse raymarch"). Into the linked list (sorted with strands and other copies) each such copy
//! marches into the coarse target alone, colour and depth, and a compute pass links the same
//! bilinear upsampling at each of its pixels (shaders/raymarch/coarse_link.comp). The copies
//! marched coarse are one range of the instance list (`arrange`); the others draw per pixel.

use super::camera::Camera;
use crate::settings::{RaymarchResolution, RenderSettings};
use glam::Vec3;

/// Pixels per coarse ray along each axis.
pub const COARSE_SCALE: u32 = 2;

/// `auto` marches coarse where a voxel at the hair's centre covers at least this many pixels
/// across: a coarse ray per voxel or closer, so the rays still sample every voxel.
pub const COARSE_MIN_VOXEL_PIXELS: f32 = COARSE_SCALE as f32;

/// Pixels across one voxel of side `voxel` centred at `center`, seen by `camera` in a view
/// `height` pixels tall.
pub fn voxel_pixels(camera: &Camera, height: u32, voxel: f32, center: Vec3) -> f32 {
    let forward = (camera.target - camera.eye).normalize_or(Vec3::NEG_Z);
    let depth = (center - camera.eye).dot(forward).max(camera.near);
    voxel * height as f32 / (2.0 * depth * (camera.fov_y * 0.5).tan())
}

/// Pixels per ray along each axis (1 or `COARSE_SCALE`) for one raymarched copy whose voxel
/// at its centre covers `voxel_pixels` across. One ray per pixel, whatever the setting, with
/// meshes (a coarse ray's colour would spread over a mesh's edge) and for a copy dithered
/// against its strands (each pixel picks its own path).
pub fn choose(settings: &RenderSettings, meshes: bool, dithered: bool, voxel_pixels: f32) -> u32 {
    if meshes || dithered {
        return 1;
    }
    match settings.raymarch_resolution {
        RaymarchResolution::Full => 1,
        RaymarchResolution::Coarse => COARSE_SCALE,
        RaymarchResolution::Auto if voxel_pixels >= COARSE_MIN_VOXEL_PIXELS => COARSE_SCALE,
        RaymarchResolution::Auto => 1,
    }
}

/// One instanced draw of raymarched copies: `count` entries of the instance list from
/// `first`, each casting one ray per `scale`² pixels.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RaymarchRange {
    pub first: u32,
    pub count: u32,
    pub scale: u32,
}

/// Orders the raymarched entries of `list` so that the coarse ones (`scale_of` > 1) are one
/// range, keeping the blended copies before the pure volumes (`InstanceLists`): the blended
/// ones per pixel, then coarse; the pure ones coarse, then per pixel. Returns the draws, at
/// most three, in list order (one where every copy has the same scale).
pub fn arrange(list: &mut super::lod::InstanceLists, scale_of: impl Fn(&[f32; 4]) -> u32) -> Vec<RaymarchRange> {
    let first = list.raster as usize;
    let (blended, volume) = (list.blended as usize, list.volume as usize);
    let group_by = |entries: &mut [[f32; 4]], coarse_first: bool| -> (u32, u32) {
        let (coarse, fine): (Vec<[f32; 4]>, Vec<[f32; 4]>) = entries.iter().partition(|e| scale_of(e) > 1);
        let (c, f) = (coarse.len() as u32, fine.len() as u32);
        let ordered = if coarse_first { [coarse, fine].concat() } else { [fine, coarse].concat() };
        entries.copy_from_slice(&ordered);
        (c, f)
    };
    let (blended_coarse, blended_fine) = group_by(&mut list.entries[first..first + blended], false);
    let (pure_coarse, pure_fine) = group_by(&mut list.entries[first + blended..first + volume], true);
    let mut at = first as u32;
    let mut ranges: Vec<RaymarchRange> = Vec::with_capacity(3);
    for (count, scale) in [(blended_fine, 1), (blended_coarse + pure_coarse, COARSE_SCALE), (pure_fine, 1)] {
        match ranges.last_mut() {
            // Nothing coarse between the two per-pixel groups: one draw.
            Some(last) if last.scale == scale && last.first + last.count == at => last.count += count,
            _ if count > 0 => ranges.push(RaymarchRange { first: at, count, scale }),
            _ => {}
        }
        at += count;
    }
    ranges
}

/// One raymarched copy marched coarse into the linked list: its entry in the instance list
/// and the view pixels its upsampled result can reach.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CoarseCopy {
    pub entry: u32,
    pub pixels: ash::vk::Rect2D,
}

/// What a frame's rays are chosen against.
pub struct FrameView<'a> {
    pub camera: &'a Camera,
    pub width: u32,
    pub height: u32,
    /// The frame draws meshes (every copy marches per pixel).
    pub meshes: bool,
    /// One copy raymarched alone (`FramePlan::direct_raymarch`): its coarse rays go to the
    /// composite, not to `CoarseCopy`s.
    pub direct: bool,
}

/// One style's raymarched copies this frame.
pub struct StyleRays {
    /// The draws, after `arrange` ordered the list's raymarched entries.
    pub ranges: Vec<RaymarchRange>,
    /// The coarse copies the linked list upsamples one at a time.
    pub coarse: Vec<CoarseCopy>,
    /// The largest voxel on screen over its raymarched copies (the nearest copy's).
    pub voxel_pixels: Option<f32>,
}

/// Chooses each raymarched copy's rays of a style centred at `center` with volume `grid`,
/// and orders `list` for them (`arrange`).
pub fn plan_style(settings: &RenderSettings, view: &FrameView, list: &mut super::lod::InstanceLists, center: Vec3, grid: super::volume::VolumeGrid) -> StyleRays {
    let offset = |e: &[f32; 4]| Vec3::new(e[0], e[1], e[2]);
    let pixels = |e: &[f32; 4]| voxel_pixels(view.camera, view.height, grid.voxel, center + offset(e));
    let voxel_pixels = list.entries[list.raster as usize..].iter().map(pixels).reduce(f32::max);
    let dithered = |e: &[f32; 4]| settings.lod_dither && e[3] < 1.0;
    let ranges = arrange(list, |e| choose(settings, view.meshes, dithered(e), pixels(e)));
    // Each coarse copy's pixels: its box on screen and the bilinear reach around it.
    let reach = 2.0 * COARSE_SCALE as f32 + 1.0;
    let coarse = ranges
        .iter()
        .filter(|r| r.scale > 1 && !view.direct)
        .flat_map(|r| r.first..r.first + r.count)
        .filter_map(|entry| {
            let o = offset(&list.entries[entry as usize]);
            let corners = (grid.origin + o, grid.origin + grid.dims.as_vec3() * grid.voxel + o);
            let pixels = super::screen_rect::covering(view.camera, [corners], reach, view.width, view.height)?;
            (pixels.extent.width > 0 && pixels.extent.height > 0).then_some(CoarseCopy { entry, pixels })
        })
        .collect();
    StyleRays { ranges, coarse, voxel_pixels }
}

/// The coarse target's side for a view side of `pixels`.
pub fn coarse_side(pixels: u32) -> u32 {
    pixels.div_ceil(COARSE_SCALE).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(value: &str) -> RenderSettings {
        let mut s = RenderSettings::default();
        s.apply(&format!("raymarch_resolution={value}")).unwrap();
        s
    }

    #[test]
    fn auto_marches_coarse_where_a_voxel_covers_two_pixels() {
        let auto = settings("auto");
        assert_eq!(choose(&auto, false, false, 3.4), COARSE_SCALE);
        assert_eq!(choose(&auto, false, false, 2.0), COARSE_SCALE);
        assert_eq!(choose(&auto, false, false, 1.99), 1);
        // Meshes and a dithered blend keep one ray per pixel, whatever the setting.
        for value in ["auto", "coarse", "full"] {
            assert_eq!(choose(&settings(value), true, false, 10.0), 1, "{value}");
            assert_eq!(choose(&settings(value), false, true, 10.0), 1, "{value}");
        }
        assert_eq!(choose(&settings("coarse"), false, false, 0.1), COARSE_SCALE);
        assert_eq!(choose(&settings("full"), false, false, 10.0), 1);
        assert_eq!((coarse_side(1280), coarse_side(721), coarse_side(1)), (640, 361, 1));
    }

    #[test]
    fn the_coarse_copies_draw_as_one_range_and_blended_ones_stay_first() {
        use super::super::lod::InstanceLists;
        // Two rasterized copies, three blended (b*) and four pure volumes (p*); w marks coarse.
        let entry = |id: f32, coarse: bool| [id, 0.0, 0.0, if coarse { 2.0 } else { 1.0 }];
        let raster = vec![entry(0.0, false), entry(1.0, false)];
        let blended = vec![entry(10.0, true), entry(11.0, false), entry(12.0, true)];
        let pure = vec![entry(20.0, false), entry(21.0, true), entry(22.0, false), entry(23.0, true)];
        let mut list = InstanceLists { entries: [raster.clone(), blended, pure].concat(), raster: 2, volume: 7, blended: 3, levels: vec![] };
        let ranges = arrange(&mut list, |e| e[3] as u32);
        let ids: Vec<f32> = list.entries.iter().map(|e| e[0]).collect();
        assert_eq!(ids, [0.0, 1.0, 11.0, 10.0, 12.0, 21.0, 23.0, 20.0, 22.0]);
        let r = |first, count, scale| RaymarchRange { first, count, scale };
        assert_eq!(ranges, [r(2, 1, 1), r(3, 4, COARSE_SCALE), r(7, 2, 1)]);
        // Each range's entries have its scale; together they hold every raymarched entry once.
        for range in &ranges {
            assert!(list.entries[range.first as usize..][..range.count as usize].iter().all(|e| e[3] as u32 == range.scale));
        }
        assert_eq!(ranges.iter().map(|r| r.count).sum::<u32>(), list.volume);
        assert_eq!(&list.entries[..2], &raster[..]);
        // All per pixel, or all coarse: one draw.
        let mut list = InstanceLists { entries: vec![entry(0.0, false); 4], raster: 1, volume: 3, blended: 1, levels: vec![] };
        assert_eq!(arrange(&mut list, |_| 1), [r(1, 3, 1)]);
        assert_eq!(arrange(&mut list, |_| 2), [r(1, 3, 2)]);
        let mut empty = InstanceLists { entries: vec![entry(0.0, false)], raster: 1, volume: 0, blended: 0, levels: vec![] };
        assert!(arrange(&mut empty, |_| 2).is_empty());
    }

    #[test]
    fn a_voxel_on_screen_follows_the_projection() {
        // 45°: a view 720 pixels tall spans 2 tan(22.5°) d = 0.828 d at depth d.
        let camera = Camera { eye: Vec3::new(0.0, 0.0, 10.0), target: Vec3::ZERO, up: Vec3::Y, fov_y: 45f32.to_radians(), aspect: 16.0 / 9.0, near: 0.1, far: 100.0 };
        let expected = 0.5 * 720.0 / (2.0 * 10.0 * 22.5f32.to_radians().tan());
        assert!((voxel_pixels(&camera, 720, 0.5, Vec3::ZERO) - expected).abs() < 1e-3);
        // Depth is along the view, not the distance: a centre off the axis is as deep.
        assert!((voxel_pixels(&camera, 720, 0.5, Vec3::new(3.0, 0.0, 0.0)) - expected).abs() < 1e-3);
        assert!((voxel_pixels(&camera, 720, 0.5, Vec3::new(0.0, 0.0, -10.0)) - expected / 2.0).abs() < 1e-3);
    }
}
