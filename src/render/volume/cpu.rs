//! CPU reference of the voxelizer: the voxels the GPU walk visits (the same fixed-point DDA,
//! so exactly the same voxels), the length it leaves in each, and the fixed-point sums. The
//! lengths come from float divisions, which the GPU may round differently by an ulp or two, so
//! tests compare the sums within a few fixed-point units.

use super::VolumeGrid;
use crate::settings::Voxelization;
use crate::shader_interface::{LENGTH_FIXED_ONE, VOXEL_FIXED_ONE};
use glam::Vec3;

const ONE: i32 = VOXEL_FIXED_ONE as i32;

/// Walk the segment a→b as the GPU does: every voxel it crosses, with the fraction of the
/// segment inside it (the fractions sum to 1).
pub fn walk_segment(grid: &VolumeGrid, a: Vec3, b: Vec3, mut visit: impl FnMut([i32; 3], f32)) {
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
    let mut walked = 0.0f32;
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
        let crossing = (num[a] as f32 / den[a] as f32).clamp(walked, 1.0);
        visit(v, crossing - walked);
        walked = crossing;
        v[a] += step[a];
        num[a] += ONE;
    }
    visit(v, 1.0 - walked);
}

/// The opacity weight of point `i`: colour alpha × thickness relative to the thickest.
fn point_weight(positions: &[[f32; 4]], colors: &[u32], i: usize, inverse_base: f32) -> f32 {
    let alpha = (colors[i] >> 24) as f32 / 255.0;
    alpha * (positions[i][3] * inverse_base).min(1.0)
}

/// CPU reference voxelization: per-voxel weighted lengths in fixed point (x fastest, then y,
/// then z), as the GPU's `voxel lengths`.
pub fn cpu_voxel_lengths(grid: &VolumeGrid, positions: &[[f32; 4]], colors: &[u32], indices: &[u32], mode: Voxelization) -> Vec<u32> {
    let mut lengths = vec![0u32; grid.voxels() as usize];
    let index = |v: [i32; 3]| ((v[2] as u32 * grid.dims.y + v[1] as u32) * grid.dims.x + v[0] as u32) as usize;
    let at = |i: u32| Vec3::new(positions[i as usize][0], positions[i as usize][1], positions[i as usize][2]);
    let base = positions.iter().map(|p| p[3]).fold(0.0f32, f32::max);
    let inverse_base = if base > 0.0 { 1.0 / base } else { 1.0 };
    let mut add = |v: [i32; 3], length_voxels: f32| {
        let units = (length_voxels * LENGTH_FIXED_ONE as f32).round() as u32;
        lengths[index(v)] += units;
    };
    for pair in indices.chunks_exact(2) {
        let (a, b) = (at(pair[0]), at(pair[1]));
        let weight = 0.5 * (point_weight(positions, colors, pair[0] as usize, inverse_base) + point_weight(positions, colors, pair[1] as usize, inverse_base));
        let length = (b - a).length() / grid.voxel * weight;
        match mode {
            Voxelization::Segments => walk_segment(grid, a, b, |v, fraction| add(v, fraction * length)),
            Voxelization::Vertices => {
                for p in [a, b] {
                    add(grid.to_fixed(p).map(|c| c / ONE), 0.5 * length);
                }
            }
        }
    }
    lengths
}
