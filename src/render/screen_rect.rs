//! The part of the view a frame's linked list can hold fragments in: the projected boxes of
//! the drawn copies' volume grids (each holds its copy's strands, their sway and the
//! raymarch's proxy box), widened by the strands' reach across their centre line. The resolve
//! walks only these pixels: everywhere else every list is empty.

use super::camera::Camera;
use ash::vk;
use glam::Vec3;

/// Pixels `[x0, x1) × [y0, y1)` covering every box (world `min`, `max`) as `camera` sees it
/// at `width` × `height`, widened by `margin` pixels. A box is cut at the near plane first:
/// nothing nearer is drawn (the rasterizers clip there), and a box around hair framed tightly
/// pokes its corners past it (the bear at 8 radii, whose near plane lies 1.05 of its bounding
/// radius in front of its centre: the whole view was walked for 200x200 pixels of hair).
/// `None` only without a near plane in front of the eye (the projection is then unbounded).
pub fn covering(camera: &Camera, boxes: impl IntoIterator<Item = (Vec3, Vec3)>, margin: f32, width: u32, height: u32) -> Option<vk::Rect2D> {
    if camera.near <= 0.0 {
        return None;
    }
    let (mut lo, mut hi) = (glam::Vec2::splat(f32::INFINITY), glam::Vec2::splat(f32::NEG_INFINITY));
    let view_projection = camera.view_projection();
    let size = glam::Vec2::new(width as f32, height as f32);
    let mut cover = |clip: glam::Vec4| {
        let pixel = (glam::Vec2::new(clip.x, clip.y) / clip.w + 1.0) * 0.5 * size;
        lo = lo.min(pixel);
        hi = hi.max(pixel);
    };
    for (min, max) in boxes {
        let corner = |c: usize| {
            let p = Vec3::new(
                if c & 1 == 0 { min.x } else { max.x },
                if c & 2 == 0 { min.y } else { max.y },
                if c & 4 == 0 { min.z } else { max.z },
            );
            view_projection * p.extend(1.0)
        };
        let clips: [glam::Vec4; 8] = std::array::from_fn(corner);
        for (c, &clip) in clips.iter().enumerate() {
            if clip.w >= camera.near {
                cover(clip);
            }
            // Each edge from this corner to a higher one: where it crosses the near plane
            // (clip space is linear along it).
            for axis in [1, 2, 4] {
                let other = clips[c | axis];
                if c & axis == 0 && (clip.w < camera.near) != (other.w < camera.near) {
                    let t = (camera.near - clip.w) / (other.w - clip.w);
                    cover(clip.lerp(other, t));
                }
            }
        }
    }
    if !(lo.x <= hi.x && lo.y <= hi.y) {
        // Every box lies nearer than the near plane: nothing can be drawn.
        return Some(vk::Rect2D { offset: vk::Offset2D { x: 0, y: 0 }, extent: vk::Extent2D { width: 0, height: 0 } });
    }
    let clamp = |v: f32, limit: u32| v.clamp(0.0, limit as f32) as u32;
    let (x0, y0) = (clamp((lo.x - margin).floor(), width), clamp((lo.y - margin).floor(), height));
    let (x1, y1) = (clamp((hi.x + margin).ceil(), width), clamp((hi.y + margin).ceil(), height));
    Some(vk::Rect2D {
        offset: vk::Offset2D { x: x0 as i32, y: y0 as i32 },
        extent: vk::Extent2D { width: x1.saturating_sub(x0), height: y1.saturating_sub(y0) },
    })
}

/// The part of `tile` inside `rect` (`None`: all of it); at least its first pixel, so that a
/// pass over it still runs (the resolve's first invocation copies the list's counters).
pub fn within(tile: vk::Rect2D, rect: Option<vk::Rect2D>) -> vk::Rect2D {
    let Some(r) = rect else { return tile };
    let x0 = tile.offset.x.max(r.offset.x);
    let y0 = tile.offset.y.max(r.offset.y);
    let x1 = (tile.offset.x + tile.extent.width as i32).min(r.offset.x + r.extent.width as i32);
    let y1 = (tile.offset.y + tile.extent.height as i32).min(r.offset.y + r.extent.height as i32);
    if x1 <= x0 || y1 <= y0 {
        return vk::Rect2D { offset: tile.offset, extent: vk::Extent2D { width: 1, height: 1 } };
    }
    vk::Rect2D { offset: vk::Offset2D { x: x0, y: y0 }, extent: vk::Extent2D { width: (x1 - x0) as u32, height: (y1 - y0) as u32 } }
}

/// `rect` grown by `pixels` on every side, within the view.
pub fn grow(rect: vk::Rect2D, pixels: u32, width: u32, height: u32) -> vk::Rect2D {
    let x0 = (rect.offset.x - pixels as i32).max(0);
    let y0 = (rect.offset.y - pixels as i32).max(0);
    let x1 = (rect.offset.x + (rect.extent.width + pixels) as i32).min(width as i32);
    let y1 = (rect.offset.y + (rect.extent.height + pixels) as i32).min(height as i32);
    vk::Rect2D { offset: vk::Offset2D { x: x0, y: y0 }, extent: vk::Extent2D { width: (x1 - x0).max(0) as u32, height: (y1 - y0).max(0) as u32 } }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn camera() -> Camera {
        Camera { eye: Vec3::new(0.0, 0.0, 10.0), target: Vec3::ZERO, up: Vec3::Y, fov_y: std::f32::consts::FRAC_PI_2, aspect: 1.0, near: 0.1, far: 100.0 }
    }

    #[test]
    fn a_box_covers_its_projection_and_the_margin() {
        // A unit cube at the origin, 10 away under a 90° field of view over 100 pixels: its
        // near face (z = 0.5, 9.5 away) spans ±0.5 / 9.5 of the half view, 50 ± 2.63 pixels.
        let r = covering(&camera(), [(Vec3::splat(-0.5), Vec3::splat(0.5))], 0.0, 100, 100).unwrap();
        let half: f32 = 50.0 * 0.5 / 9.5;
        assert_eq!((r.offset.x, r.offset.y), ((50.0 - half).floor() as i32, (50.0 - half).floor() as i32));
        assert_eq!(r.extent.width, ((50.0 + half).ceil() - (50.0 - half).floor()) as u32);
        let wide = covering(&camera(), [(Vec3::splat(-0.5), Vec3::splat(0.5))], 3.0, 100, 100).unwrap();
        assert_eq!((wide.offset.x, wide.extent.width), (r.offset.x - 3, r.extent.width + 6));
        // A second box far to the side widens it to the edge of the view.
        let both = covering(&camera(), [(Vec3::splat(-0.5), Vec3::splat(0.5)), (Vec3::new(20.0, 0.0, 0.0), Vec3::new(21.0, 1.0, 1.0))], 0.0, 100, 100).unwrap();
        assert_eq!((both.offset.x, both.offset.x + both.extent.width as i32), (r.offset.x, 100));
        // A box around the eye: cut at the near plane, the whole view.
        let around = covering(&camera(), [(Vec3::splat(-20.0), Vec3::splat(20.0))], 0.0, 100, 100).unwrap();
        assert_eq!((around.offset.x, around.offset.y, around.extent.width, around.extent.height), (0, 0, 100, 100));
        // Entirely nearer than the near plane: nothing.
        let near = covering(&camera(), [(Vec3::new(-0.5, -0.5, 9.95), Vec3::new(0.5, 0.5, 9.98))], 0.0, 100, 100).unwrap();
        assert_eq!((near.extent.width, near.extent.height), (0, 0));
        assert!(covering(&Camera { near: 0.0, ..camera() }, [(Vec3::splat(-0.5), Vec3::splat(0.5))], 0.0, 100, 100).is_none());
    }

    #[test]
    fn a_box_through_the_near_plane_covers_only_what_lies_beyond_it() {
        // The near plane at z = 5 (5 from the eye): a 2 x 2 x 12 box through it is drawn from
        // z = 5 back, whose widest part (at the plane, ±1 at depth 5) spans 50 ± 10 pixels; its
        // corners at z = 6 would have spanned 50 ± 12.5.
        let camera = Camera { near: 5.0, ..camera() };
        let r = covering(&camera, [(Vec3::new(-1.0, -1.0, -6.0), Vec3::new(1.0, 1.0, 6.0))], 0.0, 100, 100).unwrap();
        // (The far edge may round up a pixel: 60 is computed in f32.)
        assert_eq!((r.offset.x, r.offset.y), (40, 40));
        assert!((20..=21).contains(&r.extent.width) && (20..=21).contains(&r.extent.height), "{r:?}");
        // Off to the side: only the part past the plane, at x = 2..4 from depth 5 (70..90 px)
        // back to depth 16 (56.25..62.5).
        let side = covering(&camera, [(Vec3::new(2.0, -1.0, -6.0), Vec3::new(4.0, 1.0, 6.0))], 0.0, 100, 100).unwrap();
        assert_eq!(side.offset.x, 56);
        assert!((34..=35).contains(&side.extent.width), "{side:?}");
    }

    #[test]
    fn a_grown_rect_stays_within_the_view() {
        let rect = vk::Rect2D { offset: vk::Offset2D { x: 2, y: 40 }, extent: vk::Extent2D { width: 20, height: 50 } };
        let g = grow(rect, 5, 100, 80);
        assert_eq!((g.offset.x, g.offset.y, g.extent.width, g.extent.height), (0, 35, 27, 45));
        assert_eq!(grow(rect, 0, 100, 100), rect);
    }

    #[test]
    fn a_tile_keeps_what_lies_inside_the_rect_and_never_nothing() {
        let tile = vk::Rect2D { offset: vk::Offset2D { x: 0, y: 50 }, extent: vk::Extent2D { width: 100, height: 50 } };
        let rect = vk::Rect2D { offset: vk::Offset2D { x: 10, y: 40 }, extent: vk::Extent2D { width: 20, height: 20 } };
        let part = within(tile, Some(rect));
        assert_eq!((part.offset.x, part.offset.y, part.extent.width, part.extent.height), (10, 50, 20, 10));
        assert_eq!(within(tile, None), tile);
        let outside = vk::Rect2D { offset: vk::Offset2D { x: 10, y: 0 }, extent: vk::Extent2D { width: 20, height: 20 } };
        let one = within(tile, Some(outside));
        assert_eq!((one.offset.x, one.offset.y, one.extent.width, one.extent.height), (0, 50, 1, 1));
    }
}
