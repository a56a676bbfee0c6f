//! Buffers and images, all memory through gpu-allocator. Each owns its Vulkan object and its
//! allocation and gives both back when dropped; a failure half-way through `new` gives back
//! what was made before it. Owners drop them only once the GPU is done with them (the frame
//! waits on its fence; rebuilds wait for the device first).

use super::device::{DeviceShared, Owned};
use super::GpuContext;
use anyhow::{anyhow, bail, Result};
use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Weak};

/// Identity of a buffer or image for the barrier tracker: never reused (handles can be), and
/// with a liveness token the tracker watches to forget resources whose owner is gone.
#[derive(Debug)]
pub struct ResourceId {
    pub id: u64,
    alive: Arc<()>,
}

impl ResourceId {
    fn new() -> ResourceId {
        static NEXT: AtomicU64 = AtomicU64::new(1);
        ResourceId { id: NEXT.fetch_add(1, Ordering::Relaxed), alive: Arc::new(()) }
    }

    /// Dead once the resource is dropped.
    pub fn token(&self) -> Weak<()> {
        Arc::downgrade(&self.alive)
    }
}

/// Memory bound to an object; freed on drop.
struct Memory {
    allocation: Option<Allocation>,
    /// What the object's requirements asked for (the device's accounting).
    bytes: u64,
    device: Arc<DeviceShared>,
}

impl Memory {
    fn allocate(ctx: &GpuContext, name: &str, requirements: vk::MemoryRequirements, location: MemoryLocation, linear: bool) -> Result<Memory> {
        ctx.shared.check_creation(name)?;
        let allocation = ctx
            .shared
            .allocator()
            .allocate(&AllocationCreateDesc { name, requirements, location, linear, allocation_scheme: AllocationScheme::GpuAllocatorManaged })
            .map_err(|e| anyhow!("cannot allocate {} bytes for {name}: {e}", requirements.size))?;
        ctx.shared.memory_allocated(requirements.size);
        Ok(Memory { allocation: Some(allocation), bytes: requirements.size, device: ctx.shared.clone() })
    }

    fn get(&self) -> &Allocation {
        self.allocation.as_ref().expect("allocation present until drop")
    }

    fn get_mut(&mut self) -> &mut Allocation {
        self.allocation.as_mut().expect("allocation present until drop")
    }
}

impl Drop for Memory {
    fn drop(&mut self) {
        if let Some(allocation) = self.allocation.take() {
            let _ = self.device.allocator().free(allocation);
            self.device.memory_freed(self.bytes);
        }
    }
}

/// A raw buffer handle that destroys itself (before its memory is freed: fields drop in order).
struct RawBuffer {
    raw: vk::Buffer,
    device: Arc<DeviceShared>,
}

impl Drop for RawBuffer {
    fn drop(&mut self) {
        // SAFETY: created from this device, owned only here, no longer in use on the GPU.
        unsafe { self.device.raw.destroy_buffer(self.raw, None) };
        self.device.object_destroyed();
    }
}

struct RawImage {
    raw: vk::Image,
    device: Arc<DeviceShared>,
}

impl Drop for RawImage {
    fn drop(&mut self) {
        // SAFETY: as for `RawBuffer`.
        unsafe { self.device.raw.destroy_image(self.raw, None) };
        self.device.object_destroyed();
    }
}

pub struct Buffer {
    pub raw: vk::Buffer,
    pub size: u64,
    pub name: String,
    pub id: ResourceId,
    // Drop order: the texel view, the buffer, then its memory.
    texels: Option<Owned<vk::BufferView>>,
    _handle: RawBuffer,
    memory: Memory,
}

impl Buffer {
    pub fn new(ctx: &GpuContext, name: &str, size: u64, usage: vk::BufferUsageFlags, location: MemoryLocation) -> Result<Buffer> {
        let size = size.max(4);
        let device = &ctx.device;
        ctx.shared.check_creation(name)?;
        let info = vk::BufferCreateInfo::default().size(size).usage(usage).sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: a valid create info for this device.
        let raw = unsafe { device.create_buffer(&info, None) }.map_err(|e| anyhow!("cannot create {name} ({size} bytes): {e}"))?;
        ctx.shared.object_created();
        let handle = RawBuffer { raw, device: ctx.shared.clone() };
        // SAFETY: `raw` is a live buffer of this device.
        let requirements = unsafe { device.get_buffer_memory_requirements(raw) };
        let memory = Memory::allocate(ctx, name, requirements, location, true)?;
        // SAFETY: the allocation satisfies the buffer's requirements and is bound once.
        unsafe { device.bind_buffer_memory(raw, memory.get().memory(), memory.get().offset())? };
        Ok(Buffer { raw, size, name: name.to_string(), id: ResourceId::new(), texels: None, _handle: handle, memory })
    }

    /// A device-local buffer filled with `data` through a staging copy.
    pub fn with_data(ctx: &GpuContext, name: &str, data: &[u8], usage: vk::BufferUsageFlags) -> Result<Buffer> {
        let buffer = Buffer::new(ctx, name, data.len() as u64, usage | vk::BufferUsageFlags::TRANSFER_DST, MemoryLocation::GpuOnly)?;
        let mut staging = Buffer::new(ctx, &format!("{name} (staging)"), data.len() as u64, vk::BufferUsageFlags::TRANSFER_SRC, MemoryLocation::CpuToGpu)?;
        staging.mapped_mut()?[..data.len()].copy_from_slice(data);
        ctx.submit_and_wait(|cmd| {
            let region = vk::BufferCopy::default().size(data.len().max(4) as u64);
            // SAFETY: both buffers are live and large enough; the copy is waited on before
            // `staging` drops.
            unsafe { ctx.device.cmd_copy_buffer(cmd, staging.raw, buffer.raw, &[region]) };
        })?;
        Ok(buffer)
    }

    /// Give the buffer a view of all of it as `format` texels (created with UNIFORM_ or
    /// STORAGE_TEXEL_BUFFER usage), so that shaders may access it as a texel buffer: on lavapipe
    /// a texel fetch is one gather for a SIMD row, where a storage buffer load is a loop over
    /// the lanes with a bounds check each.
    pub fn with_texel_view(mut self, ctx: &GpuContext, format: vk::Format) -> Result<Buffer> {
        let texel_bytes = match format {
            vk::Format::R32G32B32A32_SFLOAT | vk::Format::R32G32B32A32_UINT => 16,
            vk::Format::R32G32_UINT => 8,
            vk::Format::R32_UINT | vk::Format::R32_SFLOAT => 4,
            _ => bail!("{}: no texel size known for {format:?}", self.name),
        };
        let texels = self.size / texel_bytes;
        let max = ctx.properties.limits.max_texel_buffer_elements as u64;
        if texels == 0 || texels > max {
            bail!("{} ({} bytes) as {format:?} texels: a texel buffer holds 1 to {max} on {}", self.name, self.size, ctx.device_name);
        }
        let info = vk::BufferViewCreateInfo::default().buffer(self.raw).format(format).offset(0).range(texels * texel_bytes);
        let what = format!("a texel view of {}", self.name);
        // SAFETY: a live buffer with texel-buffer usage; the range lies within it.
        self.texels = Some(Owned::create(&ctx.shared, &what, |d| unsafe { d.create_buffer_view(&info, None) })?);
        Ok(self)
    }

    /// The texel view (`with_texel_view`), if the buffer has one.
    pub fn texel_view(&self) -> Option<vk::BufferView> {
        self.texels.as_ref().map(|v| v.raw())
    }

    /// The host-visible bytes of a CpuToGpu / GpuToCpu buffer.
    pub fn mapped(&self) -> Result<&[u8]> {
        self.memory.get().mapped_slice().ok_or_else(|| anyhow!("{} is not host visible", self.name))
    }

    pub fn mapped_mut(&mut self) -> Result<&mut [u8]> {
        let name = &self.name;
        self.memory.get_mut().mapped_slice_mut().ok_or_else(|| anyhow!("{name} is not host visible"))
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
    pub id: ResourceId,
    // Drop order: the view, the image, then its memory.
    _view: Owned<vk::ImageView>,
    _handle: RawImage,
    _memory: Memory,
}

impl Image {
    /// A 2D (depth 1) or 3D image with one mip level and a view over all of it.
    pub fn new(ctx: &GpuContext, name: &str, extent: vk::Extent3D, format: vk::Format, usage: vk::ImageUsageFlags) -> Result<Image> {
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
        ctx.shared.check_creation(name)?;
        // SAFETY: a valid create info for this device.
        let raw = unsafe { device.create_image(&info, None) }
            .map_err(|e| anyhow!("cannot create {name} ({}x{}x{}): {e}", extent.width, extent.height, extent.depth))?;
        ctx.shared.object_created();
        let handle = RawImage { raw, device: ctx.shared.clone() };
        // SAFETY: `raw` is a live image of this device.
        let requirements = unsafe { device.get_image_memory_requirements(raw) };
        let memory = Memory::allocate(ctx, name, requirements, MemoryLocation::GpuOnly, false)?;
        // SAFETY: the allocation satisfies the image's requirements and is bound once.
        unsafe { device.bind_image_memory(raw, memory.get().memory(), memory.get().offset())? };
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(if three_d { vk::ImageViewType::TYPE_3D } else { vk::ImageViewType::TYPE_2D })
            .format(format)
            .subresource_range(full_range(aspect));
        // SAFETY: a view of the whole (bound) image.
        let view = Owned::create(&ctx.shared, name, |d| unsafe { d.create_image_view(&view_info, None) })?;
        Ok(Image {
            raw,
            view: view.raw(),
            format,
            extent,
            aspect,
            name: name.to_string(),
            bytes: requirements.size,
            id: ResourceId::new(),
            _view: view,
            _handle: handle,
            _memory: memory,
        })
    }

    pub fn extent_2d(&self) -> vk::Extent2D {
        vk::Extent2D { width: self.extent.width, height: self.extent.height }
    }
}

pub fn full_range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange::default().aspect_mask(aspect).level_count(1).layer_count(1)
}
