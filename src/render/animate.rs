//! Animate: a wind sway computed on the GPU every frame, from rest positions into the
//! positions and tangents that every later pass reads (so voxelization really runs per frame).
//!
//! Reads: frame uniforms, rest positions, strand table. Writes: hair positions, tangents.

use super::geometry::HairGeometry;
use super::graph::{buffer, FrameRecorder, Stage, Use};
use crate::gpu::pipeline;
use crate::gpu::{Buffer, DescriptorSet, GpuContext, Pipeline, PipelineLayout, Shader};
use crate::hair::PreparedHair;
use crate::shader_interface::binding;
use anyhow::Result;
use ash::vk;

pub struct AnimatePass {
    pipeline: Pipeline,
    descriptors: DescriptorSet,
    rest: Buffer,
    strands: Buffer,
    vertices: u32,
}

impl AnimatePass {
    pub fn new(ctx: &GpuContext, hair: &PreparedHair, geometry: &HairGeometry, uniforms: &Buffer) -> Result<AnimatePass> {
        let texels = vk::BufferUsageFlags::UNIFORM_TEXEL_BUFFER;
        let rest = Buffer::with_data(ctx, "rest positions", bytemuck::cast_slice(&hair.positions), texels)?.with_texel_view(ctx, vk::Format::R32G32B32A32_SFLOAT)?;
        let table = strand_table(hair);
        let strands = Buffer::with_data(ctx, "strand table", bytemuck::cast_slice(&table), texels)?.with_texel_view(ctx, vk::Format::R32G32_UINT)?;
        let shader = Shader::load("animate/animate.comp")?;
        let descriptors = DescriptorSet::for_shaders(ctx, &[&shader])?;
        descriptors.bind_buffer(binding::FRAME, uniforms)?;
        geometry.bind_points(&descriptors)?;
        descriptors.bind_buffer(binding::REST_POSITIONS, &rest)?;
        descriptors.bind_buffer(binding::STRAND_TABLE, &strands)?;
        descriptors.check_complete("animate")?;
        let layout = PipelineLayout::new(ctx, &descriptors, 4, vk::ShaderStageFlags::COMPUTE)?;
        let pipeline = pipeline::compute(ctx, &shader, &layout)?;
        Ok(AnimatePass { pipeline, descriptors, rest, strands, vertices: hair.positions.len() as u32 })
    }

    pub fn add(&self, frame: &mut FrameRecorder, geometry: &HairGeometry, uniforms: &Buffer) -> Result<()> {
        let uses = [
            buffer(uniforms, Use::StorageRead(Stage::Compute)),
            buffer(&self.rest, Use::Sampled(Stage::Compute)),
            buffer(&self.strands, Use::Sampled(Stage::Compute)),
            buffer(&geometry.positions, Use::StorageWrite(Stage::Compute)),
            buffer(&geometry.tangents, Use::StorageWrite(Stage::Compute)),
        ];
        frame.pass("animate", &uses, |ctx, cmd| {
            self.pipeline.bind(ctx, cmd, &self.descriptors);
            self.pipeline.push(ctx, cmd, bytemuck::bytes_of(&self.vertices));
            self.pipeline.dispatch_linear(ctx, cmd, self.vertices);
        })
    }

    pub fn memory(&self) -> Vec<(&'static str, u64)> {
        vec![("rest_positions", self.rest.size), ("strand_table", self.strands.size)]
    }
}

/// Each vertex's strand as (first vertex, vertex count), recovered from the line list: a
/// vertex continues a strand when a segment joins it to the vertex before it.
pub fn strand_table(hair: &PreparedHair) -> Vec<[u32; 2]> {
    let n = hair.positions.len();
    let mut joined = vec![false; n];
    for pair in hair.indices.chunks_exact(2) {
        if pair[1] == pair[0] + 1 {
            joined[pair[1] as usize] = true;
        }
    }
    let mut table = vec![[0u32; 2]; n];
    let mut first = 0;
    while first < n {
        let mut end = first + 1;
        while end < n && joined[end] {
            end += 1;
        }
        for row in &mut table[first..end] {
            *row = [first as u32, (end - first) as u32];
        }
        first = end;
    }
    table
}
