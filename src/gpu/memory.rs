//! Buffers and images, all memory through gpu-allocator. Owners destroy them explicitly
//! (`destroy`) so that teardown order stays visible and validation sees no leaks.

use super::GpuContext;
use anyhow::{anyhow, Result};
use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;

/// Memory for an object with these requirements; `destroy` runs if allocation fails.
fn allocate(
    ctx: &GpuContext,
    name: &str,
    requirements: vk::MemoryRequirements,
    location: MemoryLocation,
    linear: bool,
    destroy: impl FnOnce(),
) -> Result<Allocation> {
    ctx.allocator
        .lock()
        .unwrap()
        .allocate(&AllocationCreateDesc {
            name,
            requirements,
            location,
            linear,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        })
        .map_err(|e| {
            destroy();
            anyhow!("cannot allocate {} bytes for {name}: {e}", requirements.size)
        })
}

pub struct Buffer {
    pub raw: vk::Buffer,
    pub size: u64,
    pub name: String,
    allocation: Option<Allocation>,
}

impl Buffer {
    pub fn new(
        ctx: &GpuContext,
        name: &str,
        size: u64,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> Result<Buffer> {
        let size = size.max(4);
        let device = &ctx.device;
        let raw = unsafe {
            device.create_buffer(
                &vk::BufferCreateInfo::default().size(size).usage(usage).sharing_mode(vk::SharingMode::EXCLUSIVE),
                None,
            )?
        };
        let requirements = unsafe { device.get_buffer_memory_requirements(raw) };
        let allocation = allocate(ctx, name, requirements, location, true, || unsafe { device.destroy_buffer(raw, None) })?;
        unsafe { device.bind_buffer_memory(raw, allocation.memory(), allocation.offset())? };
        Ok(Buffer { raw, size, name: name.to_string(), allocation: Some(allocation) })
    }

    /// A device-local buffer filled with `data` through a staging copy.
    pub fn with_data(ctx: &GpuContext, name: &str, data: &[u8], usage: vk::BufferUsageFlags) -> Result<Buffer> {
        let buffer = Buffer::new(ctx, name, data.len() as u64, usage | vk::BufferUsageFlags::TRANSFER_DST, MemoryLocation::GpuOnly)?;
        let mut staging = Buffer::new(
            ctx,
            &format!("{name} (staging)"),
            data.len() as u64,
            vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::CpuToGpu,
        )?;
        staging.mapped_mut()?[..data.len()].copy_from_slice(data);
        let result = ctx.submit_and_wait(|cmd| unsafe {
            let region = vk::BufferCopy::default().size(data.len().max(4) as u64);
            ctx.device.cmd_copy_buffer(cmd, staging.raw, buffer.raw, &[region]);
        });
        staging.destroy(ctx);
        match result {
            Ok(()) => Ok(buffer),
            Err(e) => {
                let mut buffer = buffer;
                buffer.destroy(ctx);
                Err(e)
            }
        }
    }

    /// The host-visible bytes of a CpuToGpu / GpuToCpu buffer.
    pub fn mapped(&self) -> Result<&[u8]> {
        self.allocation
            .as_ref()
            .and_then(|a| a.mapped_slice())
            .ok_or_else(|| anyhow!("{} is not host visible", self.name))
    }

    pub fn mapped_mut(&mut self) -> Result<&mut [u8]> {
        let name = self.name.clone();
        self.allocation
            .as_mut()
            .and_then(|a| a.mapped_slice_mut())
            .ok_or_else(|| anyhow!("{name} is not host visible"))
    }

    pub fn destroy(&mut self, ctx: &GpuContext) {
        if let Some(allocation) = self.allocation.take() {
            unsafe { ctx.device.destroy_buffer(self.raw, None) };
            let _ = ctx.allocator.lock().unwrap().free(allocation);
        }
    }
}

pub struct Image {
    pub raw: vk::Image,
    pub view: vk::ImageView,
    pub format: vk::Format,
    pub extent: vk::Extent3D,
    pub aspect: vk::ImageAspectFlags,
    pub name: String,
    pub bytes: u64,
    allocation: Option<Allocation>,
}

impl Image {
    /// A 2D (depth 1) or 3D image with one mip level and a view over all of it.
    pub fn new(
        ctx: &GpuContext,
        name: &str,
        extent: vk::Extent3D,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
    ) -> Result<Image> {
        let device = &ctx.device;
        let three_d = extent.depth > 1;
        let aspect = match format {
            vk::Format::D32_SFLOAT | vk::Format::D16_UNORM => vk::ImageAspectFlags::DEPTH,
            _ => vk::ImageAspectFlags::COLOR,
        };
        let info = vk::ImageCreateInfo::default()
            .image_type(if three_d { vk::ImageType::TYPE_3D } else { vk::ImageType::TYPE_2D })
            .format(format)
            .extent(extent)
            .mip_levels(1)
            .array_layers(1)
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        let raw = unsafe { device.create_image(&info, None)? };
        let requirements = unsafe { device.get_image_memory_requirements(raw) };
        let allocation =
            allocate(ctx, name, requirements, MemoryLocation::GpuOnly, false, || unsafe { device.destroy_image(raw, None) })?;
        unsafe { device.bind_image_memory(raw, allocation.memory(), allocation.offset())? };
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(if three_d { vk::ImageViewType::TYPE_3D } else { vk::ImageViewType::TYPE_2D })
            .format(format)
            .subresource_range(full_range(aspect));
        let view = unsafe { device.create_image_view(&view_info, None)? };
        Ok(Image {
            raw,
            view,
            format,
            extent,
            aspect,
            name: name.to_string(),
            bytes: requirements.size,
            allocation: Some(allocation),
        })
    }

    pub fn extent_2d(&self) -> vk::Extent2D {
        vk::Extent2D { width: self.extent.width, height: self.extent.height }
    }

    pub fn destroy(&mut self, ctx: &GpuContext) {
        if let Some(allocation) = self.allocation.take() {
            unsafe {
                ctx.device.destroy_image_view(self.view, None);
                ctx.device.destroy_image(self.raw, None);
            }
            let _ = ctx.allocator.lock().unwrap().free(allocation);
        }
    }
}

pub fn full_range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange::default().aspect_mask(aspect).level_count(1).layer_count(1)
}
