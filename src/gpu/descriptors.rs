//! One descriptor set with its own layout and pool: each pass owns exactly what it binds.

use super::{Buffer, GpuContext};
use anyhow::Result;
use ash::vk;

#[derive(Clone, Copy, Debug)]
pub struct Binding {
    pub binding: u32,
    pub kind: vk::DescriptorType,
    pub stages: vk::ShaderStageFlags,
}

pub const fn binding(binding: u32, kind: vk::DescriptorType, stages: vk::ShaderStageFlags) -> Binding {
    Binding { binding, kind, stages }
}

/// Bindings 0, 1, 2, ... of the given kinds, all visible to `stages`.
pub fn sequential(kinds: &[vk::DescriptorType], stages: vk::ShaderStageFlags) -> Vec<Binding> {
    kinds.iter().enumerate().map(|(i, &kind)| binding(i as u32, kind, stages)).collect()
}

pub struct DescriptorSet {
    pub layout: vk::DescriptorSetLayout,
    pub set: vk::DescriptorSet,
    pool: vk::DescriptorPool,
}

impl DescriptorSet {
    pub fn new(ctx: &GpuContext, bindings: &[Binding]) -> Result<DescriptorSet> {
        let device = &ctx.device;
        let layout_bindings: Vec<_> = bindings
            .iter()
            .map(|b| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(b.binding)
                    .descriptor_type(b.kind)
                    .descriptor_count(1)
                    .stage_flags(b.stages)
            })
            .collect();
        let layout = unsafe {
            device.create_descriptor_set_layout(&vk::DescriptorSetLayoutCreateInfo::default().bindings(&layout_bindings), None)?
        };
        let sizes: Vec<_> = bindings
            .iter()
            .map(|b| vk::DescriptorPoolSize::default().ty(b.kind).descriptor_count(1))
            .collect();
        let pool = unsafe {
            device.create_descriptor_pool(&vk::DescriptorPoolCreateInfo::default().max_sets(1).pool_sizes(&sizes), None)?
        };
        let layouts = [layout];
        let set = unsafe {
            device.allocate_descriptor_sets(
                &vk::DescriptorSetAllocateInfo::default().descriptor_pool(pool).set_layouts(&layouts),
            )?[0]
        };
        Ok(DescriptorSet { layout, set, pool })
    }

    pub fn write_buffer(&self, ctx: &GpuContext, binding: u32, kind: vk::DescriptorType, buffer: &Buffer) {
        let info = [vk::DescriptorBufferInfo::default().buffer(buffer.raw).range(vk::WHOLE_SIZE)];
        let write = vk::WriteDescriptorSet::default()
            .dst_set(self.set)
            .dst_binding(binding)
            .descriptor_type(kind)
            .buffer_info(&info);
        unsafe { ctx.device.update_descriptor_sets(&[write], &[]) };
    }

    pub fn write_image(
        &self,
        ctx: &GpuContext,
        binding: u32,
        kind: vk::DescriptorType,
        view: vk::ImageView,
        layout: vk::ImageLayout,
        sampler: vk::Sampler,
    ) {
        let info = [vk::DescriptorImageInfo::default().image_view(view).image_layout(layout).sampler(sampler)];
        let write = vk::WriteDescriptorSet::default()
            .dst_set(self.set)
            .dst_binding(binding)
            .descriptor_type(kind)
            .image_info(&info);
        unsafe { ctx.device.update_descriptor_sets(&[write], &[]) };
    }

    pub fn destroy(&mut self, ctx: &GpuContext) {
        unsafe {
            ctx.device.destroy_descriptor_pool(self.pool, None);
            ctx.device.destroy_descriptor_set_layout(self.layout, None);
        }
    }
}
