//! Pipelines for dynamic rendering (no render-pass objects). A pipeline keeps its layout (which
//! several pipelines of one pass may share) and, for compute, the workgroup size its SPIR-V
//! declares, so dispatches are sized from the shader itself.

use super::descriptors::DescriptorSet;
use super::device::Owned;
use super::shaders::Shader;
use super::GpuContext;
use anyhow::{bail, Context as _, Result};
use ash::vk;
use std::sync::Arc;

/// A pipeline layout: one descriptor set and an optional push-constant range.
pub struct PipelineLayout {
    raw: Owned<vk::PipelineLayout>,
    push_stages: vk::ShaderStageFlags,
}

impl PipelineLayout {
    pub fn new(ctx: &GpuContext, set: &DescriptorSet, push_constant_bytes: u32, push_stages: vk::ShaderStageFlags) -> Result<Arc<PipelineLayout>> {
        let sets = [set.layout()];
        let ranges = [vk::PushConstantRange::default().stage_flags(push_stages).size(push_constant_bytes)];
        let mut info = vk::PipelineLayoutCreateInfo::default().set_layouts(&sets);
        if push_constant_bytes > 0 {
            info = info.push_constant_ranges(&ranges);
        }
        // SAFETY: a valid create info whose set layout is alive.
        let raw = Owned::create(&ctx.shared, "a pipeline layout", |d| unsafe { d.create_pipeline_layout(&info, None) })?;
        Ok(Arc::new(PipelineLayout { raw, push_stages }))
    }

    pub fn raw(&self) -> vk::PipelineLayout {
        self.raw.raw()
    }
}

/// A pipeline with the layout it was built against.
pub struct Pipeline {
    raw: Owned<vk::Pipeline>,
    pub layout: Arc<PipelineLayout>,
    pub bind_point: vk::PipelineBindPoint,
    /// The compute shader's workgroup size (1, 1, 1 for graphics).
    pub local_size: [u32; 3],
}

impl Pipeline {
    pub fn raw(&self) -> vk::Pipeline {
        self.raw.raw()
    }

    /// Bind this pipeline and `set` (set 0) for the commands that follow.
    pub fn bind(&self, ctx: &GpuContext, cmd: vk::CommandBuffer, set: &DescriptorSet) {
        // SAFETY: `cmd` is recording; the pipeline and set are alive and built for each other.
        unsafe {
            ctx.device.cmd_bind_pipeline(cmd, self.bind_point, self.raw());
            ctx.device.cmd_bind_descriptor_sets(cmd, self.bind_point, self.layout.raw(), 0, &[set.set], &[]);
        }
    }

    /// Push constants for the stages the layout declared.
    pub fn push(&self, ctx: &GpuContext, cmd: vk::CommandBuffer, bytes: &[u8]) {
        // SAFETY: `cmd` is recording; `bytes` fits the layout's range (the pass's own struct).
        unsafe { ctx.device.cmd_push_constants(cmd, self.layout.raw(), self.layout.push_stages, 0, bytes) };
    }

    /// Dispatch enough workgroups to cover `threads` invocations on each axis.
    pub fn dispatch(&self, ctx: &GpuContext, cmd: vk::CommandBuffer, threads: [u32; 3]) {
        let groups = group_counts(threads, self.local_size);
        // SAFETY: `cmd` is recording with this compute pipeline bound.
        unsafe { ctx.device.cmd_dispatch(cmd, groups[0], groups[1], groups[2]) };
    }

    /// Dispatch `count` invocations of a shader that indexes them with `linear_invocation()`
    /// (shaders/common/linear.glsl): groups beyond `LINEAR_ROW_GROUPS` wrap onto a second
    /// axis, so no element count runs into maxComputeWorkGroupCount[0].
    pub fn dispatch_linear(&self, ctx: &GpuContext, cmd: vk::CommandBuffer, count: u32) {
        let [x, y] = linear_groups(count, self.local_size[0]);
        // SAFETY: `cmd` is recording with this compute pipeline bound.
        unsafe { ctx.device.cmd_dispatch(cmd, x, y, 1) };
    }

    /// Workgroups a dispatch of `threads` needs (for limit checks before recording).
    pub fn groups_for(&self, threads: [u32; 3]) -> [u32; 3] {
        group_counts(threads, self.local_size)
    }
}

/// Workgroups per row of a linear dispatch: within every device's guaranteed 65535.
pub const LINEAR_ROW_GROUPS: u32 = 32768;

/// (x, y) workgroups covering `count` invocations of `local` each, rows of `LINEAR_ROW_GROUPS`.
pub fn linear_groups(count: u32, local: u32) -> [u32; 2] {
    let groups = count.div_ceil(local.max(1)).max(1);
    if groups <= LINEAR_ROW_GROUPS {
        [groups, 1]
    } else {
        [LINEAR_ROW_GROUPS, groups.div_ceil(LINEAR_ROW_GROUPS)]
    }
}

pub fn group_counts(threads: [u32; 3], local: [u32; 3]) -> [u32; 3] {
    [0, 1, 2].map(|i| threads[i].div_ceil(local[i].max(1)))
}

pub fn compute(ctx: &GpuContext, shader: &Shader, layout: &Arc<PipelineLayout>) -> Result<Pipeline> {
    compute_specialized(ctx, shader, layout, &[])
}

/// A compute pipeline with 32-bit specialization constants `(constant_id, value)`.
pub fn compute_specialized(ctx: &GpuContext, shader: &Shader, layout: &Arc<PipelineLayout>, constants: &[(u32, u32)]) -> Result<Pipeline> {
    let Some(local_size) = shader.reflection.local_size else { bail!("{} is not a compute shader", shader.path) };
    let module = shader.module(ctx)?;
    let entries: Vec<vk::SpecializationMapEntry> = constants
        .iter()
        .enumerate()
        .map(|(i, &(constant_id, _))| vk::SpecializationMapEntry { constant_id, offset: 4 * i as u32, size: 4 })
        .collect();
    let data: Vec<u32> = constants.iter().map(|c| c.1).collect();
    let specialization = vk::SpecializationInfo::default().map_entries(&entries).data(bytemuck::cast_slice(&data));
    let mut stage = vk::PipelineShaderStageCreateInfo::default().stage(vk::ShaderStageFlags::COMPUTE).module(module.raw()).name(c"main");
    if !constants.is_empty() {
        stage = stage.specialization_info(&specialization);
    }
    let info = vk::ComputePipelineCreateInfo::default().stage(stage).layout(layout.raw());
    let raw = Owned::create(&ctx.shared, &shader.path, |d| {
        // SAFETY: the module, layout and specialization data are alive across the call.
        unsafe { d.create_compute_pipelines(vk::PipelineCache::null(), &[info], None) }.map(|p| p[0]).map_err(|(_, e)| e)
    })
    .with_context(|| format!("cannot build the compute pipeline {}", shader.path))?;
    Ok(Pipeline { raw, layout: layout.clone(), bind_point: vk::PipelineBindPoint::COMPUTE, local_size })
}

/// What differs between the graphics pipelines of the passes.
pub struct GraphicsDesc<'a> {
    pub vertex: &'a Shader,
    /// None for depth-only pipelines.
    pub fragment: Option<&'a Shader>,
    pub topology: vk::PrimitiveTopology,
    pub color_formats: &'a [vk::Format],
    pub depth_format: Option<vk::Format>,
    pub depth_test: bool,
    pub depth_write: bool,
    /// Premultiplied-alpha "over" blending on every colour attachment.
    pub blend: bool,
    pub cull: vk::CullModeFlags,
}

pub fn graphics(ctx: &GpuContext, desc: &GraphicsDesc, layout: &Arc<PipelineLayout>) -> Result<Pipeline> {
    let vertex = desc.vertex.module(ctx)?;
    let fragment = match desc.fragment {
        Some(shader) => Some(shader.module(ctx)?),
        None => None,
    };
    let mut stages = vec![vk::PipelineShaderStageCreateInfo::default().stage(vk::ShaderStageFlags::VERTEX).module(vertex.raw()).name(c"main")];
    if let Some(module) = &fragment {
        stages.push(vk::PipelineShaderStageCreateInfo::default().stage(vk::ShaderStageFlags::FRAGMENT).module(module.raw()).name(c"main"));
    }
    // Vertices are pulled from storage buffers, so there is no vertex input state.
    let vertex_input = vk::PipelineVertexInputStateCreateInfo::default();
    let assembly = vk::PipelineInputAssemblyStateCreateInfo::default().topology(desc.topology);
    let viewport = vk::PipelineViewportStateCreateInfo::default().viewport_count(1).scissor_count(1);
    let raster = vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(vk::PolygonMode::FILL)
        .cull_mode(desc.cull)
        .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
        .line_width(1.0);
    let multisample = vk::PipelineMultisampleStateCreateInfo::default().rasterization_samples(vk::SampleCountFlags::TYPE_1);
    let depth = vk::PipelineDepthStencilStateCreateInfo::default()
        .depth_test_enable(desc.depth_test)
        .depth_write_enable(desc.depth_write)
        .depth_compare_op(vk::CompareOp::LESS);
    let attachment = vk::PipelineColorBlendAttachmentState::default()
        .blend_enable(desc.blend)
        .src_color_blend_factor(vk::BlendFactor::ONE)
        .dst_color_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
        .color_blend_op(vk::BlendOp::ADD)
        .src_alpha_blend_factor(vk::BlendFactor::ONE)
        .dst_alpha_blend_factor(vk::BlendFactor::ONE_MINUS_SRC_ALPHA)
        .alpha_blend_op(vk::BlendOp::ADD)
        .color_write_mask(vk::ColorComponentFlags::RGBA);
    let attachments = vec![attachment; desc.color_formats.len()];
    let blend = vk::PipelineColorBlendStateCreateInfo::default().attachments(&attachments);
    let mut dynamic_states = vec![vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
    if desc.topology == vk::PrimitiveTopology::LINE_LIST || desc.topology == vk::PrimitiveTopology::LINE_STRIP {
        dynamic_states.push(vk::DynamicState::LINE_WIDTH);
    }
    let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);
    let mut rendering = vk::PipelineRenderingCreateInfo::default().color_attachment_formats(desc.color_formats);
    if let Some(format) = desc.depth_format {
        rendering = rendering.depth_attachment_format(format);
    }
    let info = vk::GraphicsPipelineCreateInfo::default()
        .stages(&stages)
        .vertex_input_state(&vertex_input)
        .input_assembly_state(&assembly)
        .viewport_state(&viewport)
        .rasterization_state(&raster)
        .multisample_state(&multisample)
        .depth_stencil_state(&depth)
        .color_blend_state(&blend)
        .dynamic_state(&dynamic)
        .layout(layout.raw())
        .push_next(&mut rendering);
    let name = match desc.fragment {
        Some(f) => format!("{} + {}", desc.vertex.path, f.path),
        None => desc.vertex.path.clone(),
    };
    let raw = Owned::create(&ctx.shared, &name, |d| {
        // SAFETY: every state struct and module the create info points to lives across the call.
        unsafe { d.create_graphics_pipelines(vk::PipelineCache::null(), &[info], None) }.map(|p| p[0]).map_err(|(_, e)| e)
    })
    .with_context(|| format!("cannot build the graphics pipeline {name}"))?;
    Ok(Pipeline { raw, layout: layout.clone(), bind_point: vk::PipelineBindPoint::GRAPHICS, local_size: [1, 1, 1] })
}
