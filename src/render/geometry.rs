//! The hair's GPU buffers, built from a `PreparedHair` and rebuildable from it.

use crate::gpu::{Buffer, DescriptorSet, GpuContext};
use crate::shader_interface::binding;
use crate::hair::PreparedHair;
use anyhow::Result;
use ash::vk;

pub struct HairGeometry {
    pub positions: Buffer,
    pub tangents: Buffer,
    pub colors: Buffer,
    pub indices: Buffer,
    /// Per strand: where its segments end in `indices`, in segments (the compute rasterizer
    /// walks a strand's segments in order, shading each shared vertex once), and the strand
    /// that invocation slot walks (`strand_walk.rs`).
    pub strand_walk: Buffer,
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
        // The passes read them as texel buffers; animation writes positions and tangents as
        // storage texel buffers.
        let usage = vk::BufferUsageFlags::UNIFORM_TEXEL_BUFFER | vk::BufferUsageFlags::STORAGE_TEXEL_BUFFER;
        let (vec4, word, words) = (vk::Format::R32G32B32A32_SFLOAT, vk::Format::R32_UINT, vk::Format::R32G32_UINT);
        let upload = |name: &str, data: &[u8], usage: vk::BufferUsageFlags, format: vk::Format| {
            // A buffer may not be empty: no data keeps one zero texel (16 bytes hold any).
            let data = if data.is_empty() { &[0u8; 16][..] } else { data };
            Buffer::with_data(ctx, name, data, usage)?.with_texel_view(ctx, format)
        };
        let positions = upload("hair positions", bytemuck::cast_slice(&hair.positions), usage, vec4)?;
        let tangents = upload("hair tangents", bytemuck::cast_slice(&hair.tangents), usage, vec4)?;
        let colors = upload("hair colors", bytemuck::cast_slice(&hair.colors), usage, word)?;
        let indices = upload("hair indices", bytemuck::cast_slice(&hair.indices), usage | vk::BufferUsageFlags::INDEX_BUFFER, word)?;
        let walk = super::strand_walk::walk_table(hair);
        let strand_walk = upload("hair strand walk", bytemuck::cast_slice(&walk), usage, words)?;
        Ok(HairGeometry {
            positions,
            tangents,
            colors,
            indices,
            strand_walk,
            strands: hair.strands,
            segments: hair.segments,
            strand_ends: hair.strand_ends.clone(),
            lod_keys: hair.lod.keys.clone(),
        })
    }

    /// Bind the points (positions, tangents, colours) and the index list wherever `set`'s
    /// shaders declare them, each as they read it (storage or texel buffer).
    pub fn bind_points(&self, set: &DescriptorSet) -> Result<()> {
        set.bind_buffer(binding::HAIR_POSITIONS, &self.positions)?;
        set.bind_buffer(binding::HAIR_TANGENTS, &self.tangents)?;
        set.bind_buffer(binding::HAIR_COLORS, &self.colors)?;
        set.bind_buffer(binding::HAIR_INDICES, &self.indices)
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
            ("hair_strand_walk", self.strand_walk.size),
        ]
    }
}
