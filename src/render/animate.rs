//! Animate: a wind sway computed on the GPU every frame, from rest positions into the
//! positions and tangents that every later pass reads (so voxelization really runs per frame).
//!
//! Reads: frame uniforms, rest positions, strand table. Writes: hair positions, tangents.

use super::geometry::HairGeometry;
use super::graph::{buffer, FrameRecorder, Stage, Use};
use crate::gpu::pipeline;
use crate::gpu::{sequential, Buffer, DescriptorSet, GpuContext, Pipeline};
use crate::hair::PreparedHair;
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
        use vk::DescriptorType as D;
        let c = vk::ShaderStageFlags::COMPUTE;
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let rest = Buffer::with_data(ctx, "rest positions", bytemuck::cast_slice(&hair.positions), storage)?;
        let table = strand_table(hair);
        let strands = Buffer::with_data(ctx, "strand table", bytemuck::cast_slice(&table), storage)?;
        let kinds = [D::STORAGE_BUFFER, D::STORAGE_BUFFER, D::STORAGE_BUFFER, D::STORAGE_BUFFER, D::STORAGE_BUFFER];
        let descriptors = DescriptorSet::new(ctx, &sequential(&kinds, c))?;
        descriptors.write_buffer(ctx, 0, D::STORAGE_BUFFER, uniforms);
        descriptors.write_buffer(ctx, 1, D::STORAGE_BUFFER, &geometry.positions);
        descriptors.write_buffer(ctx, 2, D::STORAGE_BUFFER, &geometry.tangents);
        descriptors.write_buffer(ctx, 3, D::STORAGE_BUFFER, &rest);
        descriptors.write_buffer(ctx, 4, D::STORAGE_BUFFER, &strands);
        let layout = pipeline::layout(ctx, &[descriptors.layout], 4, c)?;
        let pipeline = pipeline::compute(ctx, "animate/animate.comp", layout)?;
        Ok(AnimatePass { pipeline, descriptors, rest, strands, vertices: hair.positions.len() as u32 })
    }

    pub fn add(&self, frame: &mut FrameRecorder, geometry: &HairGeometry, uniforms: &Buffer) -> Result<()> {
        let uses = [
            buffer(uniforms, Use::StorageRead(Stage::Compute)),
            buffer(&self.rest, Use::StorageRead(Stage::Compute)),
            buffer(&self.strands, Use::StorageRead(Stage::Compute)),
            buffer(&geometry.positions, Use::StorageWrite(Stage::Compute)),
            buffer(&geometry.tangents, Use::StorageWrite(Stage::Compute)),
        ];
        frame.pass("animate", &uses, |ctx, cmd| unsafe {
            let device = &ctx.device;
            device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline.raw);
            device.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, self.pipeline.layout, 0, &[self.descriptors.set], &[]);
            device.cmd_push_constants(cmd, self.pipeline.layout, vk::ShaderStageFlags::COMPUTE, 0, bytemuck::bytes_of(&self.vertices));
            device.cmd_dispatch(cmd, self.vertices.div_ceil(64), 1, 1);
        })
    }

    pub fn memory(&self) -> Vec<(&'static str, u64)> {
        vec![("rest_positions", self.rest.size), ("strand_table", self.strands.size)]
    }

    pub fn destroy(&mut self, ctx: &GpuContext) {
        self.pipeline.destroy(ctx);
        self.descriptors.destroy(ctx);
        self.rest.destroy(ctx);
        self.strands.destroy(ctx);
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
