//! One descriptor set with its own layout and pool: each pass owns exactly what it binds.
//! The layout comes from the SPIR-V of the pass's shaders (every binding they declare, with
//! the stages that declare it), so a binding can only be written with the type the shaders
//! read it as; `check_complete` says which declared binding a pass forgot. Binding what the
//! shaders do not declare does nothing (a hot-reloaded shader may stop reading something).

use super::device::Owned;
use super::reflect::ReflectedBinding;
use super::shaders::Shader;
use super::{Buffer, GpuContext, Image};
use anyhow::{bail, Result};
use ash::vk;
use std::cell::Cell;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Binding {
    pub binding: u32,
    pub kind: vk::DescriptorType,
    pub stages: vk::ShaderStageFlags,
}

/// The union of the bindings `shaders` declare (set 0), with the stages that use each.
pub fn merged_bindings(shaders: &[&Shader]) -> Result<Vec<Binding>> {
    let mut out: Vec<Binding> = Vec::new();
    for shader in shaders {
        for &ReflectedBinding { set, binding, kind, count } in &shader.reflection.bindings {
            if set != 0 || count != 1 {
                bail!("{}: binding {set}.{binding} (count {count}): passes use one set of single descriptors", shader.path);
            }
            match out.iter_mut().find(|b| b.binding == binding) {
                Some(b) if b.kind != kind => {
                    bail!("{}: binding {binding} is {kind:?} here and {:?} in another stage of the pass", shader.path, b.kind)
                }
                Some(b) => b.stages |= shader.reflection.stage,
                None => out.push(Binding { binding, kind, stages: shader.reflection.stage }),
            }
        }
    }
    out.sort_by_key(|b| b.binding);
    Ok(out)
}

pub struct DescriptorSet {
    pub set: vk::DescriptorSet,
    bindings: Vec<Binding>,
    /// Bit n: binding n has been written.
    written: Cell<u64>,
    /// Destroying the pool frees the set.
    _pool: Owned<vk::DescriptorPool>,
    layout: Owned<vk::DescriptorSetLayout>,
    device: ash::Device,
}

impl DescriptorSet {
    /// A set for the bindings that `shaders` (the stages of one pass) declare.
    pub fn for_shaders(ctx: &GpuContext, shaders: &[&Shader]) -> Result<DescriptorSet> {
        Self::new(ctx, &merged_bindings(shaders)?)
    }

    pub fn new(ctx: &GpuContext, bindings: &[Binding]) -> Result<DescriptorSet> {
        if let Some(b) = bindings.iter().find(|b| b.binding >= 64) {
            bail!("binding {} is beyond the 64 this renderer tracks", b.binding);
        }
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
        let layout_info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&layout_bindings);
        // SAFETY: a valid create info; bindings are unique (merged).
        let layout = Owned::create(&ctx.shared, "a descriptor set layout", |d| unsafe { d.create_descriptor_set_layout(&layout_info, None) })?;
        let mut sizes: Vec<vk::DescriptorPoolSize> = Vec::new();
        for b in bindings {
            match sizes.iter_mut().find(|s| s.ty == b.kind) {
                Some(s) => s.descriptor_count += 1,
                None => sizes.push(vk::DescriptorPoolSize::default().ty(b.kind).descriptor_count(1)),
            }
        }
        if sizes.is_empty() {
            // A pool needs at least one size, even for a set with no bindings.
            sizes.push(vk::DescriptorPoolSize::default().ty(vk::DescriptorType::STORAGE_BUFFER).descriptor_count(1));
        }
        let pool_info = vk::DescriptorPoolCreateInfo::default().max_sets(1).pool_sizes(&sizes);
        // SAFETY: a valid create info.
        let pool = Owned::create(&ctx.shared, "a descriptor pool", |d| unsafe { d.create_descriptor_pool(&pool_info, None) })?;
        ctx.shared.check_creation("a descriptor set")?;
        let layouts = [layout.raw()];
        let info = vk::DescriptorSetAllocateInfo::default().descriptor_pool(pool.raw()).set_layouts(&layouts);
        // SAFETY: the pool was sized for exactly this set; the set is freed with the pool.
        let set = unsafe { ctx.device.allocate_descriptor_sets(&info)? }[0];
        Ok(DescriptorSet { set, bindings: bindings.to_vec(), written: Cell::new(0), _pool: pool, layout, device: ctx.device.clone() })
    }

    pub fn layout(&self) -> vk::DescriptorSetLayout {
        self.layout.raw()
    }

    /// Whether the shaders of this set declare `binding`.
    pub fn has(&self, binding: u32) -> bool {
        self.bindings.iter().any(|b| b.binding == binding)
    }

    fn kind(&self, binding: u32) -> Option<vk::DescriptorType> {
        self.bindings.iter().find(|b| b.binding == binding).map(|b| b.kind)
    }

    fn write(&self, binding: u32, write: vk::WriteDescriptorSet) {
        // SAFETY: the set is live and not in use by a pending submission (passes rebind only
        // between frames, after the device is idle); the write's infos live across the call.
        unsafe { self.device.update_descriptor_sets(&[write.dst_set(self.set).dst_binding(binding)], &[]) };
        self.written.set(self.written.get() | 1 << binding);
    }

    /// Bind a whole buffer at `binding`: a uniform or storage buffer there, or a texel buffer
    /// through the buffer's texel view (the shaders choose how they read it).
    pub fn bind_buffer(&self, binding: u32, buffer: &Buffer) -> Result<()> {
        let Some(kind) = self.kind(binding) else { return Ok(()) };
        match kind {
            vk::DescriptorType::STORAGE_BUFFER | vk::DescriptorType::UNIFORM_BUFFER => {
                let info = [vk::DescriptorBufferInfo::default().buffer(buffer.raw).range(vk::WHOLE_SIZE)];
                self.write(binding, vk::WriteDescriptorSet::default().descriptor_type(kind).buffer_info(&info));
            }
            vk::DescriptorType::UNIFORM_TEXEL_BUFFER | vk::DescriptorType::STORAGE_TEXEL_BUFFER => {
                let Some(view) = buffer.texel_view() else {
                    bail!("binding {binding} reads {} as texels, and it has no texel view", buffer.name);
                };
                let views = [view];
                self.write(binding, vk::WriteDescriptorSet::default().descriptor_type(kind).texel_buffer_view(&views));
            }
            _ => bail!("binding {binding} is {kind:?}, not a buffer ({})", buffer.name),
        }
        Ok(())
    }

    /// Bind a storage image (GENERAL layout) at `binding`.
    pub fn bind_storage_image(&self, binding: u32, image: &Image) -> Result<()> {
        let Some(kind) = self.kind(binding) else { return Ok(()) };
        if kind != vk::DescriptorType::STORAGE_IMAGE {
            bail!("binding {binding} is {kind:?}, not a storage image ({})", image.name);
        }
        let info = [vk::DescriptorImageInfo::default().image_view(image.view).image_layout(vk::ImageLayout::GENERAL)];
        self.write(binding, vk::WriteDescriptorSet::default().descriptor_type(kind).image_info(&info));
        Ok(())
    }

    /// Bind an image sampled through `sampler` (SHADER_READ_ONLY layout) at `binding`.
    pub fn bind_sampled(&self, binding: u32, image: &Image, sampler: vk::Sampler) -> Result<()> {
        let Some(kind) = self.kind(binding) else { return Ok(()) };
        if kind != vk::DescriptorType::COMBINED_IMAGE_SAMPLER {
            bail!("binding {binding} is {kind:?}, not a sampled image ({})", image.name);
        }
        let info = [vk::DescriptorImageInfo::default()
            .image_view(image.view)
            .image_layout(vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL)
            .sampler(sampler)];
        self.write(binding, vk::WriteDescriptorSet::default().descriptor_type(kind).image_info(&info));
        Ok(())
    }

    /// Fails, naming them, if some binding the shaders declare was never written.
    pub fn check_complete(&self, pass: &str) -> Result<()> {
        let written = self.written.get();
        let missing: Vec<u32> = self.bindings.iter().map(|b| b.binding).filter(|b| written & (1 << b) == 0).collect();
        if !missing.is_empty() {
            bail!("{pass}: its shaders declare bindings {missing:?} that it never writes");
        }
        Ok(())
    }
}
