//! The hair's GPU buffers, built from a `PreparedHair` and rebuildable from it.

use crate::gpu::{Buffer, GpuContext};
use crate::hair::PreparedHair;
use anyhow::{bail, Result};
use ash::vk;

pub struct HairGeometry {
    pub positions: Buffer,
    pub tangents: Buffer,
    pub colors: Buffer,
    pub indices: Buffer,
    /// Per strand: where its segments end in `indices`, in segments (the compute rasterizer
    /// walks a strand's segments in order, shading each shared vertex once).
    pub strand_segment_ends: Buffer,
    pub strands: usize,
    pub segments: usize,
    /// Per strand: (points, indices) before the next one (`PreparedHair::strand_ends`).
    strand_ends: Vec<[u32; 2]>,
    /// The strand level of detail's keys, ascending (`PreparedHair::lod`).
    lod_keys: Vec<f32>,
}

/// What a frame draws of a style: the first `strands` strands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DrawCounts {
    pub strands: u32,
    pub points: u32,
    pub indices: u32,
}

impl DrawCounts {
    pub fn segments(&self) -> u32 {
        self.indices / 2
    }
}

impl HairGeometry {
    pub fn new(ctx: &GpuContext, hair: &PreparedHair) -> Result<HairGeometry> {
        let limit = ctx.properties.limits.max_storage_buffer_range as u64;
        let position_bytes = std::mem::size_of_val(hair.positions.as_slice()) as u64;
        if position_bytes > limit {
            bail!(
                "the hair has {} points ({position_bytes} bytes per attribute), more than one storage buffer binding holds on {} ({limit} bytes)",
                hair.positions.len(),
                ctx.device_name
            );
        }
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let positions = Buffer::with_data(ctx, "hair positions", bytemuck::cast_slice(&hair.positions), storage)?;
        let tangents = Buffer::with_data(ctx, "hair tangents", bytemuck::cast_slice(&hair.tangents), storage)?;
        let colors = Buffer::with_data(ctx, "hair colors", bytemuck::cast_slice(&hair.colors), storage)?;
        let indices = Buffer::with_data(
            ctx,
            "hair indices",
            bytemuck::cast_slice(&hair.indices),
            vk::BufferUsageFlags::INDEX_BUFFER | storage,
        )?;
        let ends: Vec<u32> = hair.strand_ends.iter().map(|e| e[1] / 2).collect();
        // A storage buffer may not be empty: a hair without strands keeps one zero.
        let ends = if ends.is_empty() { vec![0] } else { ends };
        let strand_segment_ends = Buffer::with_data(ctx, "hair strand ends", bytemuck::cast_slice(&ends), storage)?;
        Ok(HairGeometry {
            positions,
            tangents,
            colors,
            indices,
            strand_segment_ends,
            strands: hair.strands,
            segments: hair.segments,
            strand_ends: hair.strand_ends.clone(),
            lod_keys: hair.lod.keys.clone(),
        })
    }

    /// The first round(ratio · strands) strands (at least one).
    pub fn counts(&self, ratio: f32) -> DrawCounts {
        let (strands, points, indices) = crate::hair::prepare::strand_prefix(&self.strand_ends, ratio);
        DrawCounts { strands, points, indices }
    }

    /// What the strand level of detail draws at target ratio `target` (`strand_lod.rs`),
    /// within the first `strand_ratio` of the strands (at least one).
    pub fn lod_counts(&self, strand_ratio: f32, target: f32) -> DrawCounts {
        let (strands, points, indices) = crate::hair::prepare::lod_prefix(&self.strand_ends, &self.lod_keys, strand_ratio, target);
        DrawCounts { strands, points, indices }
    }

    pub fn memory(&self) -> Vec<(&'static str, u64)> {
        vec![
            ("hair_positions", self.positions.size),
            ("hair_tangents", self.tangents.size),
            ("hair_colors", self.colors.size),
            ("hair_indices", self.indices.size),
            ("hair_strand_ends", self.strand_segment_ends.size),
        ]
    }
}
