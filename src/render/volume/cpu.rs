//! CPU reference of the voxelizer: the exact sequence of voxels the GPU walk visits, and the
//! counts it leaves (tests compare the GPU's counts with these bit for bit).

use super::VolumeGrid;
use crate::settings::Voxelization;
use crate::shader_interface::VOXEL_FIXED_ONE;
use glam::Vec3;

const ONE: i32 = VOXEL_FIXED_ONE as i32;

/// CPU reference of the segment walk (the exact sequence of voxels the GPU visits).
pub fn walk_segment(grid: &VolumeGrid, a: Vec3, b: Vec3, mut visit: impl FnMut([i32; 3])) {
    let (p0, p1) = (grid.to_fixed(a), grid.to_fixed(b));
    let mut v = p0.map(|c| c / ONE);
    let last = p1.map(|c| c / ONE);
    let d = [0, 1, 2].map(|i| p1[i] - p0[i]);
    let step = d.map(|x| x.signum());
    let den = d.map(|x| x.abs());
    let mut num = [0, 1, 2].map(|i| {
        let face = if step[i] > 0 { (v[i] + 1) * ONE } else { v[i] * ONE };
        (face - p0[i]).abs()
    });
    let remaining = (0..3).map(|i| (last[i] - v[i]).abs()).sum::<i32>();
    visit(v);
    for _ in 0..remaining {
        let mut axis: Option<usize> = None;
        for i in 0..3 {
            if den[i] == 0 || v[i] == last[i] {
                continue;
            }
            match axis {
                None => axis = Some(i),
                Some(a) if num[i] * den[a] < num[a] * den[i] => axis = Some(i),
                _ => {}
            }
        }
        let Some(a) = axis else { break };
        v[a] += step[a];
        num[a] += ONE;
        visit(v);
    }
}

/// CPU reference voxelization: per-voxel counts (x fastest, then y, then z).
pub fn cpu_voxel_counts(grid: &VolumeGrid, positions: &[[f32; 4]], indices: &[u32], mode: Voxelization) -> Vec<u32> {
    let mut counts = vec![0u32; grid.voxels() as usize];
    let index = |v: [i32; 3]| ((v[2] as u32 * grid.dims.y + v[1] as u32) * grid.dims.x + v[0] as u32) as usize;
    let at = |i: u32| Vec3::new(positions[i as usize][0], positions[i as usize][1], positions[i as usize][2]);
    match mode {
        Voxelization::Segments => {
            for pair in indices.chunks_exact(2) {
                walk_segment(grid, at(pair[0]), at(pair[1]), |v| counts[index(v)] += 1);
            }
        }
        Voxelization::Vertices => {
            for p in positions {
                let v = grid.to_fixed(Vec3::new(p[0], p[1], p[2])).map(|c| c / ONE);
                counts[index(v)] += 1;
            }
        }
    }
    counts
}

