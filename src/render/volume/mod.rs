//! The volume path: a grid over the hair (this file), the volumes on it (`resources`), the
//! per-frame voxelization of the strands into them (`voxelize`), the light-transmittance
//! volume (`transmittance`) and the CPU reference of the voxelizer (`cpu`).

pub mod cpu;
pub mod resources;
pub mod transmittance;
pub mod voxelize;

pub use cpu::{cpu_voxel_lengths, walk_segment};
pub use resources::{create_samplers, VolumeResources, VolumeSamplers};
pub use transmittance::TransmittancePass;
pub use voxelize::VoxelizePass;

use crate::settings::RenderSettings;
use crate::shader_interface::VOXEL_FIXED_ONE;
use glam::{UVec3, Vec3};

pub use crate::shader_interface::OCCUPANCY_CELL;
/// Density voxels per side of a lighting cell (the transmittance and AO caches): 2, the
/// moments' half resolution, or 4 where the grid is over `fine_up_to` voxels along a side.
/// Still hair lights its volume once per build (and light), so every automatic grid gets 2:
/// read between cells of 4, a strand at the hair's surface took much of its light from the
/// near-empty cells around it (AO alone at 640x360 against the reference: the bear at 2 radii
/// +22%, the ponytail at 3 +20%; with cells of 2 +6% and +9%). Moving hair (`animate`)
/// relights every frame: there 4 beyond 128 voxels, so that a march per cell costs less than
/// a march per shaded pixel (cells of 2 took the default view's moving frame from 459 to 751
/// ms). Manual grids beyond the automatic maximum take 4 either way.
pub fn lighting_cell(dims: UVec3, relit_every_frame: bool) -> u32 {
    // An automatic grid is at most MAX_AUTO_RESOLUTION voxels plus its border (`around`).
    let fine_up_to = if relit_every_frame { 128 } else { MAX_AUTO_RESOLUTION + GRID_BORDER };
    if dims.max_element() > fine_up_to {
        4
    } else {
        2
    }
}
/// Largest automatic resolution along the longest side (the reference's fixed size).
pub const MAX_AUTO_RESOLUTION: u32 = 256;
/// Smallest automatic resolution of a hair a few dozen pixels tall: below it the volume's
/// halo (1.5 voxels: the box splat read through the trilinear tent) widens the silhouette,
/// and the raymarched hair grows by a third (straight at 32 radii, 640x360: 488 hair pixels
/// at 16 voxels, 359 at 64, 383 for the reference). 64³ costs little wherever it applies.
pub const SMALL_HAIR_RESOLUTION: u32 = 64;
/// Voxels per pixel of the hair's diameter at most where `SMALL_HAIR_RESOLUTION` would be
/// finer: rays a pixel apart through a much finer grid miss the hair's thin parts (ponytail
/// at 100 radii: 15 hair pixels at 64 voxels against the reference's 34).
pub const MAX_VOXELS_PER_PIXEL: f32 = 3.0;
pub const MIN_AUTO_RESOLUTION: u32 = 16;

/// Where the volume lies and how finely it is divided.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VolumeGrid {
    pub origin: Vec3,
    /// Edge of one (cubic) voxel, world units.
    pub voxel: f32,
    pub dims: UVec3,
    /// Voxels per side of a cell of the lighting caches (`lighting_cell`).
    pub lighting_cell: u32,
}

/// Voxels a grid adds to the hair's extent along each axis: one of border on either side.
pub const GRID_BORDER: u32 = 2;

impl VolumeGrid {
    /// A grid over `[min, max]` with `resolution` voxels along the longest side, plus one
    /// voxel of border on every side so trilinear filtering never clips the hair; its lighting
    /// recomputed every frame or not (`lighting_cell`).
    pub fn around(min: Vec3, max: Vec3, resolution: u32, relit_every_frame: bool) -> VolumeGrid {
        let extent = (max - min).max(Vec3::splat(1e-6));
        let inner = resolution.max(2) as f32;
        let voxel = extent.max_element() / inner;
        let dims = (extent / voxel).ceil().as_uvec3().max(UVec3::ONE) + UVec3::splat(GRID_BORDER);
        VolumeGrid { origin: min - Vec3::splat(voxel), voxel, dims, lighting_cell: lighting_cell(dims, relit_every_frame) }
    }

    pub fn voxels(&self) -> u64 {
        self.dims.x as u64 * self.dims.y as u64 * self.dims.z as u64
    }

    /// (step in voxels, step count) for `raymarch_steps` (0: one sample per voxel).
    pub fn raymarch_step(&self, raymarch_steps: u32) -> (f32, u32) {
        let diagonal = self.dims.as_vec3().length();
        match raymarch_steps {
            0 => (1.0, diagonal.ceil() as u32 + 1),
            n => (diagonal / n as f32, n + 1),
        }
    }

    /// Fixed-point (1/`VOXEL_FIXED_ONE` voxel) coordinates of a world point, as the GPU
    /// computes them.
    pub fn to_fixed(&self, p: Vec3) -> [i32; 3] {
        let scale = VOXEL_FIXED_ONE as f32 / self.voxel;
        let q = ((p - self.origin) * scale).floor();
        let limit = self.dims.as_ivec3() * VOXEL_FIXED_ONE as i32 - 1;
        [0, 1, 2].map(|i| (q[i] as i32).clamp(0, limit[i]))
    }
}

/// The volume resolution for this view: about one voxel per two pixels of the hair's
/// projected size, at least `SMALL_HAIR_RESOLUTION` (or `MAX_VOXELS_PER_PIXEL` per pixel
/// where that is less), within [`MIN_AUTO_RESOLUTION`, `MAX_AUTO_RESOLUTION`]; or the
/// setting when it is not 0.
pub fn choose_resolution(settings: &RenderSettings, radius: f32, distance: f32, fov_y: f32, height: u32) -> u32 {
    if settings.volume_resolution != 0 {
        return settings.volume_resolution;
    }
    let projected = radius * height as f32 / (distance.max(radius * 1e-3) * (fov_y * 0.5).tan());
    let small = (MAX_VOXELS_PER_PIXEL * projected).min(SMALL_HAIR_RESOLUTION as f32);
    let wanted = (projected / 2.0).max(small).ceil() as u32;
    wanted.div_ceil(8).saturating_mul(8).clamp(MIN_AUTO_RESOLUTION, MAX_AUTO_RESOLUTION)
}


#[cfg(test)]
mod tests {
    use super::*;

    /// The automatic resolution at `radii` bounding radii, 360 pixels tall, 45° field of view.
    fn at(radii: f32) -> u32 {
        choose_resolution(&RenderSettings::default(), 1.0, radii, 45f32.to_radians(), 360)
    }

    #[test]
    fn the_automatic_resolution_follows_the_hair_on_screen() {
        // Close: capped; mid-range: a voxel per two pixels of the diameter (217 px at 4 radii).
        assert_eq!(at(1.0), MAX_AUTO_RESOLUTION);
        assert_eq!(at(4.0), 112);
        // Small hair (54 and 27 px at 16 and 32 radii): the small-hair floor.
        assert_eq!(at(16.0), SMALL_HAIR_RESOLUTION);
        assert_eq!(at(32.0), SMALL_HAIR_RESOLUTION);
        // Tiny hair (8.7 px at 100 radii): at most three voxels per pixel, then the minimum.
        assert_eq!(at(100.0), 32);
        assert_eq!(at(500.0), MIN_AUTO_RESOLUTION);
        // A set resolution is kept.
        let mut s = RenderSettings::default();
        s.apply("volume_resolution=40").unwrap();
        assert_eq!(choose_resolution(&s, 1.0, 500.0, 0.8, 360), 40);
    }

    #[test]
    fn still_hair_is_lit_in_fine_cells_on_every_automatic_grid() {
        let grid = |resolution: u32, moving: bool| VolumeGrid::around(Vec3::ZERO, Vec3::new(1.0, 2.0, 1.0), resolution, moving);
        for resolution in [MIN_AUTO_RESOLUTION, 128, 200, MAX_AUTO_RESOLUTION] {
            assert_eq!(grid(resolution, false).lighting_cell, 2, "still, {resolution}");
        }
        // Relit every frame: coarse beyond 128 voxels (border included).
        assert_eq!(grid(126, true).lighting_cell, 2);
        assert_eq!(grid(200, true).lighting_cell, 4);
        // A manual grid beyond the automatic maximum: coarse either way.
        assert_eq!(grid(512, false).lighting_cell, 4);
        assert_eq!(grid(512, true).lighting_cell, 4);
    }
}
