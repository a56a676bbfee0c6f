//! Meshes: the scene's opaque triangle meshes (a head under the hair), Lambert shaded and
//! shadowed through the shadow map, which they also draw into. They write depth before any
//! hair is drawn, so strands and the raymarcher behind them are hidden; their colour goes to
//! a layer of its own that the composite puts between the hair and the background (so the
//! hair-pixel count stays the hair's).
//!
//! Reads: frame uniforms, instance offsets, mesh positions / normals / albedo / indices, the
//! shadow map. Writes: the mesh colour layer and depth; the shadow map (`add_shadow`).

use super::draw::set_viewport;
use super::graph::{buffer, image, FrameRecorder, Stage, Use};
use super::shadow_map::{shadow_desc, ShadowMap};
use super::targets::{Targets, COLOR_FORMAT, DEPTH_FORMAT};
use crate::gpu::pipeline::{self, GraphicsDesc};
use crate::gpu::{Buffer, DescriptorSet, GpuContext, Pipeline, PipelineLayout, Shader};
use crate::mesh::Mesh;
use crate::shader_interface::binding;
use anyhow::Result;
use ash::vk;

pub struct MeshPass {
    shade: Pipeline,
    shadow: Pipeline,
    descriptors: DescriptorSet,
    positions: Buffer,
    normals: Buffer,
    albedo: Buffer,
    indices: Buffer,
    index_count: u32,
}

impl MeshPass {
    /// Every mesh merged into one set of buffers, drawn with one call.
    pub fn new(ctx: &GpuContext, meshes: &[Mesh], uniforms: &Buffer, instances: &Buffer, shadow: &ShadowMap) -> Result<MeshPass> {
        let (mut positions, mut normals, mut albedo, mut indices) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for mesh in meshes {
            let base = positions.len() as u32;
            positions.extend(mesh.positions.iter().map(|p| p.extend(1.0).to_array()));
            normals.extend(mesh.normals.iter().map(|n| n.extend(0.0).to_array()));
            albedo.extend(std::iter::repeat_n(mesh.albedo.extend(1.0).to_array(), mesh.positions.len()));
            indices.extend(mesh.indices.iter().map(|i| i + base));
        }
        let storage = vk::BufferUsageFlags::STORAGE_BUFFER;
        let positions = Buffer::with_data(ctx, "mesh positions", bytemuck::cast_slice(&positions), storage)?;
        let normals = Buffer::with_data(ctx, "mesh normals", bytemuck::cast_slice(&normals), storage)?;
        let albedo = Buffer::with_data(ctx, "mesh albedo", bytemuck::cast_slice(&albedo), storage)?;
        let index_count = indices.len() as u32;
        let indices = Buffer::with_data(ctx, "mesh indices", bytemuck::cast_slice(&indices), vk::BufferUsageFlags::INDEX_BUFFER)?;
        let vertex = Shader::load("meshes/mesh.vert")?;
        let fragment = Shader::load("meshes/mesh.frag")?;
        let shadow_vertex = Shader::load("meshes/mesh_shadow.vert")?;
        let descriptors = DescriptorSet::for_shaders(ctx, &[&vertex, &fragment, &shadow_vertex])?;
        descriptors.bind_buffer(binding::FRAME, uniforms)?;
        descriptors.bind_buffer(binding::MESH_POSITIONS, &positions)?;
        descriptors.bind_buffer(binding::MESH_NORMALS, &normals)?;
        descriptors.bind_buffer(binding::MESH_ALBEDO, &albedo)?;
        descriptors.bind_buffer(binding::INSTANCES, instances)?;
        shadow.bind(&descriptors)?;
        descriptors.check_complete("meshes")?;
        let layout = PipelineLayout::new(ctx, &descriptors, 0, vk::ShaderStageFlags::empty())?;
        let shade = pipeline::graphics(
            ctx,
            &GraphicsDesc {
                vertex: &vertex,
                fragment: Some(&fragment),
                topology: vk::PrimitiveTopology::TRIANGLE_LIST,
                color_formats: &[COLOR_FORMAT],
                depth_format: Some(DEPTH_FORMAT),
                depth_test: true,
                depth_write: true,
                blend: false,
                cull: vk::CullModeFlags::NONE,
            },
            &layout,
        )?;
        let shadow_pipeline = pipeline::graphics(ctx, &shadow_desc(&shadow_vertex, None, vk::PrimitiveTopology::TRIANGLE_LIST), &layout)?;
        let pass = MeshPass { shade, shadow: shadow_pipeline, descriptors, positions, normals, albedo, indices, index_count };
        Ok(pass)
    }

    pub fn bind_shadow_map(&self, shadow: &ShadowMap) -> Result<()> {
        shadow.bind(&self.descriptors)
    }

    pub fn bind_instances(&self, instances: &Buffer) -> Result<()> {
        self.descriptors.bind_buffer(binding::INSTANCES, instances)
    }

    fn geometry_uses(&self, stage: Stage) -> Vec<(super::graph::Resource<'_>, Use)> {
        vec![buffer(&self.positions, Use::StorageRead(stage)), buffer(&self.indices, Use::IndexInput)]
    }

    /// Draw the meshes into the shadow map (cleared first if `clear`).
    pub fn add_shadow(&self, frame: &mut FrameRecorder, map: &ShadowMap, uniforms: &Buffer, instances: (&Buffer, u32), clear: bool) -> Result<()> {
        let (instance_buffer, count) = instances;
        let mut uses = self.geometry_uses(Stage::Vertex);
        uses.push(buffer(uniforms, Use::StorageRead(Stage::Vertex)));
        uses.push(buffer(instance_buffer, Use::StorageRead(Stage::Vertex)));
        uses.push(image(&map.map, Use::DepthAttachment));
        frame.pass("shadow_map", &uses, |ctx, cmd| {
            map.begin_rendering(ctx, cmd, clear);
            self.draw(ctx, cmd, &self.shadow, count);
        })
    }

    /// Shade the meshes into `targets.mesh_color`, writing depth.
    pub fn add(&self, frame: &mut FrameRecorder, targets: &Targets, uniforms: &Buffer, instances: (&Buffer, u32), map: &ShadowMap) -> Result<()> {
        let (instance_buffer, count) = instances;
        let mut uses = self.geometry_uses(Stage::Vertex);
        uses.extend([
            buffer(&self.normals, Use::StorageRead(Stage::Vertex)),
            buffer(&self.albedo, Use::StorageRead(Stage::Vertex)),
            buffer(uniforms, Use::StorageRead(Stage::Vertex)),
            buffer(uniforms, Use::StorageRead(Stage::Fragment)),
            buffer(instance_buffer, Use::StorageRead(Stage::Vertex)),
            image(&map.map, Use::Sampled(Stage::Fragment)),
            image(&targets.mesh_color, Use::ColorAttachment),
            image(&targets.depth, Use::DepthAttachment),
        ]);
        frame.pass("meshes", &uses, |ctx, cmd| {
            let extent = targets.extent();
            let color = [vk::RenderingAttachmentInfo::default()
                .image_view(targets.mesh_color.view)
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::LOAD)
                .store_op(vk::AttachmentStoreOp::STORE)];
            let depth = vk::RenderingAttachmentInfo::default()
                .image_view(targets.depth.view)
                .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::LOAD)
                .store_op(vk::AttachmentStoreOp::STORE);
            let rendering = vk::RenderingInfo::default()
                .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent })
                .layer_count(1)
                .color_attachments(&color)
                .depth_attachment(&depth);
            // SAFETY: `cmd` is recording; the attachments are in the layouts the pass declared.
            unsafe { ctx.device.cmd_begin_rendering(cmd, &rendering) };
            set_viewport(&ctx.device, cmd, extent);
            self.draw(ctx, cmd, &self.shade, count);
        })
    }

    /// Bind and draw inside the caller's rendering; ends it.
    fn draw(&self, ctx: &GpuContext, cmd: vk::CommandBuffer, pipeline: &Pipeline, instances: u32) {
        pipeline.bind(ctx, cmd, &self.descriptors);
        let device = &ctx.device;
        // SAFETY: inside the caller's rendering scope with `pipeline` bound; the index buffer
        // holds `index_count` indices into the bound mesh buffers.
        unsafe {
            device.cmd_bind_index_buffer(cmd, self.indices.raw, 0, vk::IndexType::UINT32);
            device.cmd_draw_indexed(cmd, self.index_count, instances, 0, 0, 0);
            device.cmd_end_rendering(cmd);
        }
    }

    pub fn memory(&self) -> Vec<(&'static str, u64)> {
        vec![
            ("mesh_positions", self.positions.size),
            ("mesh_normals", self.normals.size),
            ("mesh_albedo", self.albedo.size),
            ("mesh_indices", self.indices.size),
        ]
    }
}
