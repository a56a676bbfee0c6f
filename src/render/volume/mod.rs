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
/// Density voxels per side of a transmittance cell: 2, or 4 for volumes over 128 voxels
/// along a side, so that a march per cell costs less than a march per shaded pixel
/// (cells³ × cell-steps against pixels × voxel-steps) while shadows stay smooth.
pub fn transmittance_cell(dims: UVec3) -> u32 {
    if dims.max_element() > 128 { 4 } else { 2 }
}
/// Largest automatic resolution along the longest side (the reference's fixed size).
pub const MAX_AUTO_RESOLUTION: u32 = 256;
pub const MIN_AUTO_RESOLUTION: u32 = 16;

/// Where the volume lies and how finely it is divided.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VolumeGrid {
    pub origin: Vec3,
    /// Edge of one (cubic) voxel, world units.
    pub voxel: f32,
    pub dims: UVec3,
}

impl VolumeGrid {
    /// A grid over `[min, max]` with `resolution` voxels along the longest side, plus one
    /// voxel of border on every side so trilinear filtering never clips the hair.
    pub fn around(min: Vec3, max: Vec3, resolution: u32) -> VolumeGrid {
        let extent = (max - min).max(Vec3::splat(1e-6));
        let inner = resolution.max(2) as f32;
        let voxel = extent.max_element() / inner;
        let dims = (extent / voxel).ceil().as_uvec3().max(UVec3::ONE) + UVec3::splat(2);
        VolumeGrid { origin: min - Vec3::splat(voxel), voxel, dims }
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
/// projected size, within [16, 256]; or the setting when it is not 0.
pub fn choose_resolution(settings: &RenderSettings, radius: f32, distance: f32, fov_y: f32, height: u32) -> u32 {
    if settings.volume_resolution != 0 {
        return settings.volume_resolution;
    }
    let projected = radius * height as f32 / (distance.max(radius * 1e-3) * (fov_y * 0.5).tan());
    let wanted = (projected / 2.0).ceil() as u32;
    wanted.div_ceil(8).saturating_mul(8).clamp(MIN_AUTO_RESOLUTION, MAX_AUTO_RESOLUTION)
}

