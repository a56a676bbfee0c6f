//! Pipeline construction for dynamic rendering (no render-pass objects).

use super::{shaders, GpuContext};
use anyhow::{Context as _, Result};
use ash::vk;

/// A pipeline with the layout it was built against.
pub struct Pipeline {
    pub raw: vk::Pipeline,
    pub layout: vk::PipelineLayout,
    pub bind_point: vk::PipelineBindPoint,
}

impl Pipeline {
    pub fn destroy(&mut self, ctx: &GpuContext) {
        unsafe {
            ctx.device.destroy_pipeline(self.raw, None);
            ctx.device.destroy_pipeline_layout(self.layout, None);
        }
    }
}

pub fn layout(
    ctx: &GpuContext,
    sets: &[vk::DescriptorSetLayout],
    push_constant_bytes: u32,
    push_stages: vk::ShaderStageFlags,
) -> Result<vk::PipelineLayout> {
    let ranges = [vk::PushConstantRange::default().stage_flags(push_stages).size(push_constant_bytes)];
    let mut info = vk::PipelineLayoutCreateInfo::default().set_layouts(sets);
    if push_constant_bytes > 0 {
        info = info.push_constant_ranges(&ranges);
    }
    Ok(unsafe { ctx.device.create_pipeline_layout(&info, None)? })
}

pub fn compute(ctx: &GpuContext, shader: &str, layout: vk::PipelineLayout) -> Result<Pipeline> {
    let module = shaders::create_module(ctx, shader)?;
    let stage = vk::PipelineShaderStageCreateInfo::default()
        .stage(vk::ShaderStageFlags::COMPUTE)
        .module(module)
        .name(c"main");
    let info = vk::ComputePipelineCreateInfo::default().stage(stage).layout(layout);
    let result = unsafe { ctx.device.create_compute_pipelines(vk::PipelineCache::null(), &[info], None) };
    unsafe { ctx.device.destroy_shader_module(module, None) };
    let raw = result.map_err(|(_, e)| e).with_context(|| format!("cannot build the compute pipeline {shader}"))?[0];
    Ok(Pipeline { raw, layout, bind_point: vk::PipelineBindPoint::COMPUTE })
}

/// What differs between the graphics pipelines of the passes.
pub struct GraphicsDesc<'a> {
    pub vertex: &'a str,
    /// None for depth-only pipelines.
    pub fragment: Option<&'a str>,
    pub topology: vk::PrimitiveTopology,
    pub color_formats: &'a [vk::Format],
    pub depth_format: Option<vk::Format>,
    pub depth_test: bool,
    pub depth_write: bool,
    /// Premultiplied-alpha "over" blending on every colour attachment.
    pub blend: bool,
}

pub fn graphics(ctx: &GpuContext, desc: &GraphicsDesc, layout: vk::PipelineLayout) -> Result<Pipeline> {
    graphics_culled(ctx, desc, layout, vk::CullModeFlags::NONE)
}

pub fn graphics_culled(
    ctx: &GpuContext,
    desc: &GraphicsDesc,
    layout: vk::PipelineLayout,
    cull: vk::CullModeFlags,
) -> Result<Pipeline> {
    let vertex = shaders::create_module(ctx, desc.vertex)?;
    let fragment = match desc.fragment {
        Some(path) => Some(shaders::create_module(ctx, path)?),
        None => None,
    };
    let mut stages =
        vec![vk::PipelineShaderStageCreateInfo::default().stage(vk::ShaderStageFlags::VERTEX).module(vertex).name(c"main")];
    if let Some(module) = fragment {
        stages.push(
            vk::PipelineShaderStageCreateInfo::default().stage(vk::ShaderStageFlags::FRAGMENT).module(module).name(c"main"),
        );
    }
    // Vertices are pulled from storage buffers, so there is no vertex input state.
    let vertex_input = vk::PipelineVertexInputStateCreateInfo::default();
    let assembly = vk::PipelineInputAssemblyStateCreateInfo::default().topology(desc.topology);
    let viewport = vk::PipelineViewportStateCreateInfo::default().viewport_count(1).scissor_count(1);
    let raster = vk::PipelineRasterizationStateCreateInfo::default()
        .polygon_mode(vk::PolygonMode::FILL)
        .cull_mode(cull)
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
        .layout(layout)
        .push_next(&mut rendering);
    let result = unsafe { ctx.device.create_graphics_pipelines(vk::PipelineCache::null(), &[info], None) };
    unsafe {
        ctx.device.destroy_shader_module(vertex, None);
        if let Some(module) = fragment {
            ctx.device.destroy_shader_module(module, None);
        }
    }
    let raw = result
        .map_err(|(_, e)| e)
        .with_context(|| format!("cannot build the graphics pipeline {} + {:?}", desc.vertex, desc.fragment))?[0];
    Ok(Pipeline { raw, layout, bind_point: vk::PipelineBindPoint::GRAPHICS })
}
