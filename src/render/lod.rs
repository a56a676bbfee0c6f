//! Hybrid level of detail: each hair instance picks its own level, 0 (strands) to 1
//! (volume), from smoothstep(lod_near, lod_far, distance in bounding radii) — or from its
//! size on screen — so a crowd mixes both paths in one frame. Strand coverage is scaled by
//! (1 - level) and volume coverage by the level; both go into the one linked list, so the
//! cross-fade is sorted. With `lod_dither`, each pixel picks one path by an ordered dither.

use crate::settings::{LodMode, RenderSettings, RendererKind};
use glam::Vec3;

/// tan(22.5°): the field of view that `LodMode::Coverage` refers its distances to.
const REFERENCE_HALF_FOV_TAN: f32 = 0.414_213_57;

/// Offsets of `count` copies on a square grid in the XZ plane, centred on the origin.
pub fn instance_offsets(count: u32, radius: f32) -> Vec<Vec3> {
    let side = (count as f32).sqrt().ceil() as u32;
    let spacing = 2.2 * radius;
    let half = (side as f32 - 1.0) * 0.5;
    (0..count)
        .map(|i| Vec3::new(((i % side) as f32 - half) * spacing, 0.0, ((i / side) as f32 - half) * spacing))
        .collect()
}

/// The centre nearest the eye (the rasterized copy whose strand level of detail needs the
/// most strands), if any.
pub fn nearest(eye: Vec3, centers: impl IntoIterator<Item = Vec3>) -> Option<Vec3> {
    centers.into_iter().min_by(|a, b| (*a - eye).length_squared().total_cmp(&(*b - eye).length_squared()))
}

/// The point of a copy's bounding sphere (`center`, `radius`) nearest the eye, where its
/// strands are largest on screen (the centre itself for an eye at the centre).
pub fn nearest_point(eye: Vec3, center: Vec3, radius: f32) -> Vec3 {
    center + (eye - center).normalize_or_zero() * radius
}

/// The bounding sphere of every copy (centre, radius).
pub fn crowd_sphere(center: Vec3, radius: f32, offsets: &[Vec3]) -> (Vec3, f32) {
    let reach = offsets.iter().map(|o| o.length()).fold(0.0f32, f32::max);
    (center, radius + reach)
}

fn smoothstep(edge0: f32, edge1: f32, x: f32) -> f32 {
    let t = ((x - edge0) / (edge1 - edge0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// The level of one instance seen from `eye`: 0 = strands only, 1 = volume only.
pub fn level(settings: &RenderSettings, eye: Vec3, instance_center: Vec3, radius: f32, fov_y: f32) -> f32 {
    match settings.renderer {
        // The GPU draws the reference renderer's scene (its preview) as strands.
        RendererKind::Raster | RendererKind::Reference => 0.0,
        RendererKind::Raymarch => 1.0,
        RendererKind::Hybrid => {
            let distance = (eye - instance_center).length() / radius.max(1e-12);
            let measure = match settings.lod_mode {
                LodMode::Distance => distance,
                // The distance at which the hair would fill as much of the view's height
                // through a 45° field of view: the same size on screen, the same level.
                LodMode::Coverage => distance * (fov_y * 0.5).tan() / REFERENCE_HALF_FOV_TAN,
            };
            smoothstep(settings.lod_near, settings.lod_far, measure)
        }
    }
}

/// This frame's instances: the rasterized ones (level < 1) first, then the raymarched ones
/// (level > 0), each as (offset xyz, level); of these, first the `blended` copies that are
/// rasterized too (0 < level < 1), then the pure volumes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct InstanceLists {
    pub entries: Vec<[f32; 4]>,
    pub raster: u32,
    pub volume: u32,
    pub blended: u32,
    /// Every instance's level, in instance order.
    pub levels: Vec<f32>,
}

pub fn instance_lists(settings: &RenderSettings, eye: Vec3, center: Vec3, radius: f32, fov_y: f32, offsets: &[Vec3]) -> InstanceLists {
    let levels: Vec<f32> = offsets.iter().map(|&o| level(settings, eye, center + o, radius, fov_y)).collect();
    let mut lists = InstanceLists { levels: levels.clone(), ..Default::default() };
    for (o, &l) in offsets.iter().zip(&levels) {
        if l < 1.0 {
            lists.entries.push([o.x, o.y, o.z, l]);
            lists.raster += 1;
        }
    }
    for pure in [false, true] {
        for (o, &l) in offsets.iter().zip(&levels) {
            if l > 0.0 && (l >= 1.0) == pure {
                lists.entries.push([o.x, o.y, o.z, l]);
                lists.volume += 1;
                lists.blended += u32::from(!pure);
            }
        }
    }
    lists
}

impl InstanceLists {
    /// The entries that hold each copy once, as (first, count) ranges: the rasterized copies,
    /// then the pure volumes (the blended ones are among the rasterized).
    pub fn each_copy_once(&self) -> [(u32, u32); 2] {
        [(0, self.raster), (self.raster + self.blended, self.volume - self.blended)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearest_point_lies_on_the_sphere_towards_the_eye() {
        let p = nearest_point(Vec3::new(0.0, 0.0, 10.0), Vec3::new(0.0, 0.0, 2.0), 3.0);
        assert!((p - Vec3::new(0.0, 0.0, 5.0)).length() < 1e-6, "{p}");
        assert_eq!(nearest_point(Vec3::ONE, Vec3::ONE, 3.0), Vec3::ONE);
    }

    #[test]
    fn hybrid_defaults_are_pure_raster_near_and_pure_volume_far() {
        let mut s = RenderSettings::default();
        s.edit(|d| d.renderer = RendererKind::Hybrid).unwrap();
        let fov = 45f32.to_radians();
        // Pure strands up to lod_near (8), pure volume from lod_far (16).
        assert_eq!(level(&s, Vec3::new(0.0, 0.0, 8.0), Vec3::ZERO, 1.0, fov), 0.0);
        assert_eq!(level(&s, Vec3::new(0.0, 0.0, 16.0), Vec3::ZERO, 1.0, fov), 1.0);
        let mid = level(&s, Vec3::new(0.0, 0.0, 11.0), Vec3::ZERO, 1.0, fov);
        assert!(mid > 0.0 && mid < 1.0);
        // Coverage mode: the same size on screen gives the same level whatever the units.
        s.edit(|d| d.lod_mode = LodMode::Coverage).unwrap();
        let a = level(&s, Vec3::new(0.0, 0.0, 11.0), Vec3::ZERO, 1.0, fov);
        let b = level(&s, Vec3::new(0.0, 0.0, 1100.0), Vec3::ZERO, 100.0, fov);
        assert!((a - b).abs() < 1e-6 && a > 0.0);
        // A narrower field of view makes the hair bigger on screen: a lower level.
        let narrow = level(&s, Vec3::new(0.0, 0.0, 11.0), Vec3::ZERO, 1.0, 25f32.to_radians());
        assert!(narrow < a);
    }

    #[test]
    fn lists_put_each_instance_where_its_level_says() {
        let mut s = RenderSettings::default();
        s.edit(|d| d.renderer = RendererKind::Hybrid).unwrap();
        let offsets = [Vec3::ZERO, Vec3::new(0.0, 0.0, -10.0), Vec3::new(0.0, 0.0, -100.0)];
        let l = instance_lists(&s, Vec3::new(0.0, 0.0, 1.5), Vec3::ZERO, 1.0, 0.8, &offsets);
        assert_eq!(l.levels[0], 0.0);
        assert!(l.levels[1] > 0.0 && l.levels[1] < 1.0);
        assert_eq!(l.levels[2], 1.0);
        assert_eq!((l.raster, l.volume), (2, 2));
        assert_eq!(l.entries.len(), 4);
        // The blended copy (rasterized and raymarched) leads the raymarched ones, whatever
        // the copies' order, and is drawn once where each copy is drawn once.
        let reordered = [offsets[0], offsets[2], offsets[1]];
        let l = instance_lists(&s, Vec3::new(0.0, 0.0, 1.5), Vec3::ZERO, 1.0, 0.8, &reordered);
        assert_eq!((l.raster, l.volume, l.blended), (2, 2, 1));
        let z: Vec<f32> = l.entries.iter().map(|e| e[2]).collect();
        assert_eq!(z, [0.0, -10.0, -10.0, -100.0]);
        let once: Vec<f32> = l.each_copy_once().iter().flat_map(|&(first, n)| (first..first + n).map(|i| z[i as usize])).collect();
        assert_eq!(once, [0.0, -10.0, -100.0]);
    }
}
