//! A window's surface and swapchain: creation and recreation, acquire, and a present that
//! blits the renderer's (already sRGB-encoded) output image into the swapchain image.
//!
//! One frame in flight: the present submission is waited on with a fence before `present`
//! returns, so the command buffer and the acquire semaphore are free for the next frame.

use super::device::{CommandBuffer, DeviceShared, InstanceOwner, Owned};
use super::GpuContext;
use anyhow::{bail, Context as _, Result};
use ash::vk;
use raw_window_handle::{RawDisplayHandle, RawWindowHandle};
use std::ffi::{CStr, CString};
use std::sync::Arc;

/// Instance extensions a surface for this display needs.
pub fn required_instance_extensions(display: RawDisplayHandle) -> Result<Vec<CString>> {
    let names = ash_window::enumerate_required_extensions(display).context("no Vulkan surface support for this display")?;
    // SAFETY: ash-window returns pointers to static, NUL-terminated extension names.
    Ok(names.iter().map(|&p| unsafe { CStr::from_ptr(p) }.to_owned()).collect())
}

/// Device extensions the swapchain needs.
pub fn required_device_extensions() -> Vec<CString> {
    vec![ash::khr::swapchain::NAME.to_owned()]
}

/// What `present` did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Presented {
    /// The frame is on screen.
    Shown,
    /// The swapchain no longer matches the window; it was recreated and the frame dropped.
    Recreated,
    /// The window has no area (minimised); nothing was shown.
    Skipped,
}

/// The window's surface; destroyed before the instance (it holds the instance's owner).
struct Surface {
    raw: vk::SurfaceKHR,
    loader: ash::khr::surface::Instance,
    _instance: Arc<InstanceOwner>,
}

impl Drop for Surface {
    fn drop(&mut self) {
        // SAFETY: the swapchain made from it is destroyed first (field order in `Swapchain`).
        unsafe { self.loader.destroy_surface(self.raw, None) };
    }
}

/// A swapchain handle, destroyed with the device it came from.
struct SwapchainHandle {
    raw: vk::SwapchainKHR,
    loader: ash::khr::swapchain::Device,
    _device: Arc<DeviceShared>,
}

impl Drop for SwapchainHandle {
    fn drop(&mut self) {
        // SAFETY: the owner waits for the device before replacing or dropping the swapchain.
        unsafe { self.loader.destroy_swapchain(self.raw, None) };
    }
}

pub struct Swapchain {
    ctx: Arc<GpuContext>,
    images: Vec<vk::Image>,
    /// One per image, when the images can be colour attachments (for an overlay).
    views: Vec<Owned<vk::ImageView>>,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    pub present_mode: vk::PresentModeKHR,
    vsync: bool,
    /// Signalled by acquire, waited on by the blit.
    acquired: Owned<vk::Semaphore>,
    /// One per swapchain image: signalled by the blit, waited on by the presentation engine.
    blitted: Vec<Owned<vk::Semaphore>>,
    fence: Owned<vk::Fence>,
    cmd: CommandBuffer,
    loader: ash::khr::swapchain::Device,
    // Drop order: the swapchain before its surface.
    swapchain: Option<SwapchainHandle>,
    surface: Surface,
}

fn semaphore(ctx: &GpuContext) -> Result<Owned<vk::Semaphore>> {
    // SAFETY: a valid create info.
    Owned::create(&ctx.shared, "a semaphore", |d| unsafe { d.create_semaphore(&vk::SemaphoreCreateInfo::default(), None) })
}

impl Swapchain {
    /// A surface for the window and a swapchain of `size` (the window's inner size).
    pub fn new(
        ctx: Arc<GpuContext>,
        display: RawDisplayHandle,
        window: RawWindowHandle,
        size: (u32, u32),
        vsync: bool,
    ) -> Result<Swapchain> {
        let surface_loader = ash::khr::surface::Instance::new(&ctx.entry, &ctx.instance);
        // SAFETY: the handles come from a live window that outlives the swapchain (the viewer
        // drops the swapchain before the window).
        let raw = unsafe { ash_window::create_surface(&ctx.entry, &ctx.instance, display, window, None) }
            .context("cannot create a Vulkan surface for the window")?;
        let surface = Surface { raw, loader: surface_loader, _instance: ctx.shared.instance.clone() };
        // SAFETY: a query on this instance's physical device and surface.
        let supported = unsafe {
            surface.loader.get_physical_device_surface_support(ctx.physical_device, ctx.queue_family, surface.raw)
        };
        if !matches!(supported, Ok(true)) {
            bail!("{} cannot present to this window from its graphics queue", ctx.device_name);
        }
        let loader = ash::khr::swapchain::Device::new(&ctx.instance, &ctx.device);
        let acquired = semaphore(&ctx)?;
        let fence = ctx.fence()?;
        let cmd = CommandBuffer::allocate(&ctx.command_pool)?;
        let mut chain = Swapchain {
            ctx: ctx.clone(),
            images: Vec::new(),
            views: Vec::new(),
            format: vk::Format::UNDEFINED,
            extent: vk::Extent2D { width: 0, height: 0 },
            present_mode: vk::PresentModeKHR::FIFO,
            vsync,
            acquired,
            blitted: Vec::new(),
            fence,
            cmd,
            loader,
            swapchain: None,
            surface,
        };
        chain.recreate(size)?;
        Ok(chain)
    }

    /// Present with or without waiting for vertical blank from now on (a new swapchain).
    pub fn set_vsync(&mut self, vsync: bool, size: (u32, u32)) -> Result<()> {
        if vsync == self.vsync {
            return Ok(());
        }
        self.vsync = vsync;
        self.recreate(size)
    }

    /// (Re)build the swapchain for a window of `size`. A window without area leaves no
    /// swapchain (extent 0x0) until a later call with a real size.
    pub fn recreate(&mut self, size: (u32, u32)) -> Result<()> {
        let ctx = self.ctx.clone();
        ctx.wait_idle()?;
        let pd = ctx.physical_device;
        let surface = self.surface.raw;
        // SAFETY: queries on this instance's physical device and surface.
        let caps = unsafe { self.surface.loader.get_physical_device_surface_capabilities(pd, surface)? };
        let extent = if caps.current_extent.width != u32::MAX {
            caps.current_extent
        } else {
            vk::Extent2D {
                width: size.0.clamp(caps.min_image_extent.width, caps.max_image_extent.width),
                height: size.1.clamp(caps.min_image_extent.height, caps.max_image_extent.height),
            }
        };
        let old = self.swapchain.take();
        self.images.clear();
        self.views.clear();
        self.blitted.clear();
        if extent.width == 0 || extent.height == 0 {
            self.extent = extent;
            return Ok(());
        }
        if !caps.supported_usage_flags.contains(vk::ImageUsageFlags::TRANSFER_DST) {
            bail!("the window's swapchain images cannot be blitted to (no TRANSFER_DST usage)");
        }

        // SAFETY: as above.
        let formats = unsafe { self.surface.loader.get_physical_device_surface_formats(pd, surface)? };
        // UNORM: the output image is sRGB-encoded already; an _SRGB format would encode twice.
        let format = [vk::Format::B8G8R8A8_UNORM, vk::Format::R8G8B8A8_UNORM]
            .into_iter()
            .find_map(|want| formats.iter().find(|f| f.format == want).copied())
            .with_context(|| format!("the window offers no B8G8R8A8_UNORM or R8G8B8A8_UNORM format ({formats:?})"))?;
        // SAFETY: as above.
        let modes = unsafe { self.surface.loader.get_physical_device_surface_present_modes(pd, surface)? };
        let present_mode = if self.vsync {
            vk::PresentModeKHR::FIFO
        } else {
            [vk::PresentModeKHR::IMMEDIATE, vk::PresentModeKHR::MAILBOX]
                .into_iter()
                .find(|m| modes.contains(m))
                .unwrap_or(vk::PresentModeKHR::FIFO)
        };
        // Colour attachment too where offered: an overlay (the panel) is drawn after the blit.
        let mut usage = vk::ImageUsageFlags::TRANSFER_DST;
        if caps.supported_usage_flags.contains(vk::ImageUsageFlags::COLOR_ATTACHMENT) {
            usage |= vk::ImageUsageFlags::COLOR_ATTACHMENT;
        }
        let mut count = caps.min_image_count + 1;
        if caps.max_image_count > 0 {
            count = count.min(caps.max_image_count);
        }
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(surface)
            .min_image_count(count)
            .image_format(format.format)
            .image_color_space(format.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(usage)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(Self::composite_alpha(caps.supported_composite_alpha))
            .present_mode(present_mode)
            .clipped(true)
            .old_swapchain(old.as_ref().map_or(vk::SwapchainKHR::null(), |o| o.raw));
        ctx.shared.check_creation("the swapchain")?;
        // SAFETY: a valid create info for this surface; the old swapchain is retired by it and
        // destroyed right after (the device is idle).
        let created = unsafe { self.loader.create_swapchain(&info, None) };
        drop(old);
        let raw = created.context("cannot create the swapchain")?;
        self.swapchain = Some(SwapchainHandle { raw, loader: self.loader.clone(), _device: ctx.shared.clone() });
        // SAFETY: a query on the swapchain just created.
        self.images = unsafe { self.loader.get_swapchain_images(raw)? };
        for &image in &self.images {
            self.blitted.push(semaphore(&ctx)?);
            if usage.contains(vk::ImageUsageFlags::COLOR_ATTACHMENT) {
                let info = vk::ImageViewCreateInfo::default()
                    .image(image)
                    .view_type(vk::ImageViewType::TYPE_2D)
                    .format(format.format)
                    .subresource_range(crate::gpu::memory::full_range(vk::ImageAspectFlags::COLOR));
                // SAFETY: a view of a live swapchain image; dropped before the swapchain.
                self.views.push(Owned::create(&ctx.shared, "a swapchain view", |d| unsafe { d.create_image_view(&info, None) })?);
            }
        }
        self.format = format.format;
        self.extent = extent;
        self.present_mode = present_mode;
        log::info!(
            "swapchain: {}x{} {:?} {:?}, {} images",
            extent.width,
            extent.height,
            format.format,
            present_mode,
            self.images.len()
        );
        Ok(())
    }

    /// Whether `present` can draw an overlay (the images are colour attachments).
    pub fn supports_overlay(&self) -> bool {
        !self.views.is_empty() && self.views.len() == self.images.len()
    }

    fn composite_alpha(supported: vk::CompositeAlphaFlagsKHR) -> vk::CompositeAlphaFlagsKHR {
        [
            vk::CompositeAlphaFlagsKHR::OPAQUE,
            vk::CompositeAlphaFlagsKHR::INHERIT,
            vk::CompositeAlphaFlagsKHR::PRE_MULTIPLIED,
            vk::CompositeAlphaFlagsKHR::POST_MULTIPLIED,
        ]
        .into_iter()
        .find(|&a| supported.contains(a))
        .unwrap_or(vk::CompositeAlphaFlagsKHR::OPAQUE)
    }

    /// Show a frame: acquire a swapchain image, record `prepare` (which must leave the source
    /// image in TRANSFER_SRC_OPTIMAL and return it with its size: `Renderer::output_for_transfer`),
    /// blit it over the whole swapchain image, present, and wait for the blit. `size` is the
    /// window's inner size, for recreation when the swapchain is out of date or suboptimal.
    /// `overlay`, if any, records draws over the blitted image inside a dynamic rendering
    /// pass (one colour attachment of `format`, loaded and stored, no depth); it is skipped
    /// where the images cannot be colour attachments (`supports_overlay`).
    pub fn present(
        &mut self,
        size: (u32, u32),
        prepare: impl FnOnce(vk::CommandBuffer) -> (vk::Image, vk::Extent2D),
        overlay: Option<&mut dyn FnMut(vk::CommandBuffer, vk::Extent2D) -> Result<()>>,
    ) -> Result<Presented> {
        let Some(swapchain) = self.swapchain.as_ref().map(|s| s.raw) else {
            if size.0 == 0 || size.1 == 0 {
                return Ok(Presented::Skipped);
            }
            self.recreate(size)?;
            return Ok(if self.swapchain.is_none() { Presented::Skipped } else { Presented::Recreated });
        };
        // SAFETY: a live swapchain; the semaphore is unsignalled (the last blit waited on it).
        let acquired = unsafe { self.loader.acquire_next_image(swapchain, u64::MAX, self.acquired.raw(), vk::Fence::null()) };
        let (index, mut stale) = match acquired {
            Ok((index, suboptimal)) => (index, suboptimal),
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => {
                self.recreate(size)?;
                return Ok(Presented::Recreated);
            }
            Err(e) => return Err(e).context("cannot acquire a swapchain image"),
        };
        let image = self.images[index as usize];
        let device = &self.ctx.device;
        let cmd = self.cmd.raw();
        // SAFETY: the last submission of `cmd` was waited on (one frame in flight).
        unsafe {
            device.reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty())?;
            device.begin_command_buffer(
                cmd,
                &vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
            )?;
        }
        let (source, source_extent) = prepare(cmd);
        let range = crate::gpu::memory::full_range(vk::ImageAspectFlags::COLOR);
        let to_dst = vk::ImageMemoryBarrier2::default()
            // Ordered after the acquire semaphore's wait (at the transfer stage).
            .src_stage_mask(vk::PipelineStageFlags2::ALL_TRANSFER)
            .src_access_mask(vk::AccessFlags2::NONE)
            .dst_stage_mask(vk::PipelineStageFlags2::ALL_TRANSFER)
            .dst_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
            .old_layout(vk::ImageLayout::UNDEFINED)
            .new_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
            .image(image)
            .subresource_range(range);
        let overlay = overlay.filter(|_| self.supports_overlay());
        let to_present = if overlay.is_some() {
            vk::ImageMemoryBarrier2::default()
                .src_stage_mask(vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT)
                .src_access_mask(vk::AccessFlags2::COLOR_ATTACHMENT_WRITE)
                .old_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
        } else {
            vk::ImageMemoryBarrier2::default()
                .src_stage_mask(vk::PipelineStageFlags2::ALL_TRANSFER)
                .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
                .old_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
        }
        .dst_stage_mask(vk::PipelineStageFlags2::NONE)
        .dst_access_mask(vk::AccessFlags2::NONE)
        .new_layout(vk::ImageLayout::PRESENT_SRC_KHR)
        .image(image)
        .subresource_range(range);
        let layers = vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1);
        let corner = |e: vk::Extent2D| [vk::Offset3D::default(), vk::Offset3D { x: e.width as i32, y: e.height as i32, z: 1 }];
        let region = vk::ImageBlit::default()
            .src_subresource(layers)
            .src_offsets(corner(source_extent))
            .dst_subresource(layers)
            .dst_offsets(corner(self.extent));
        // SAFETY: `cmd` is recording; `source` is in TRANSFER_SRC (the caller's `prepare`).
        unsafe {
            device.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().image_memory_barriers(&[to_dst]));
            device.cmd_blit_image(
                cmd,
                source,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                image,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[region],
                vk::Filter::NEAREST,
            );
        }
        if let Some(draw) = overlay {
            let to_attachment = vk::ImageMemoryBarrier2::default()
                .src_stage_mask(vk::PipelineStageFlags2::ALL_TRANSFER)
                .src_access_mask(vk::AccessFlags2::TRANSFER_WRITE)
                .dst_stage_mask(vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT)
                .dst_access_mask(vk::AccessFlags2::COLOR_ATTACHMENT_READ | vk::AccessFlags2::COLOR_ATTACHMENT_WRITE)
                .old_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
                .new_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .image(image)
                .subresource_range(range);
            let attachments = [vk::RenderingAttachmentInfo::default()
                .image_view(self.views[index as usize].raw())
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::LOAD)
                .store_op(vk::AttachmentStoreOp::STORE)];
            let rendering = vk::RenderingInfo::default()
                .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: self.extent })
                .layer_count(1)
                .color_attachments(&attachments);
            // SAFETY: `cmd` is recording; the view is of the image being drawn.
            unsafe {
                device.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().image_memory_barriers(&[to_attachment]));
                device.cmd_begin_rendering(cmd, &rendering);
            }
            let drawn = draw(cmd, self.extent);
            // SAFETY: closes the rendering begun above.
            unsafe { device.cmd_end_rendering(cmd) };
            if let Err(e) = drawn {
                // SAFETY: leaves `cmd` executable-or-invalid; it is reset before its next use.
                unsafe { device.end_command_buffer(cmd)? };
                return Err(e.context("recording the overlay"));
            }
        }
        // SAFETY: `cmd` is recording.
        unsafe {
            device.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().image_memory_barriers(&[to_present]));
            device.end_command_buffer(cmd)?;
        }
        let blitted = self.blitted[index as usize].raw();
        let waits = [vk::SemaphoreSubmitInfo::default()
            .semaphore(self.acquired.raw())
            .stage_mask(vk::PipelineStageFlags2::ALL_TRANSFER)];
        let signals = [vk::SemaphoreSubmitInfo::default()
            .semaphore(blitted)
            .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS)];
        let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
        let submit = vk::SubmitInfo2::default()
            .wait_semaphore_infos(&waits)
            .command_buffer_infos(&cmds)
            .signal_semaphore_infos(&signals);
        self.ctx.submit(&[submit], self.fence.raw()).context("cannot submit the present blit")?;

        let swapchains = [swapchain];
        let indices = [index];
        let wait = [blitted];
        let info = vk::PresentInfoKHR::default().wait_semaphores(&wait).swapchains(&swapchains).image_indices(&indices);
        // SAFETY: the queue is used under its lock; the semaphore is signalled by the blit.
        let presented = self.ctx.with_queue(|queue| unsafe { self.loader.queue_present(queue, &info) });
        // SAFETY: the fence was submitted with the blit above.
        let waited = unsafe {
            let r = device.wait_for_fences(&[self.fence.raw()], true, u64::MAX);
            r.and_then(|_| device.reset_fences(&[self.fence.raw()]))
        };
        waited.context("waiting for the present blit")?;
        match presented {
            Ok(suboptimal) => stale |= suboptimal,
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => stale = true,
            Err(e) => return Err(e).context("cannot present"),
        }
        if stale {
            self.recreate(size)?;
            return Ok(Presented::Recreated);
        }
        Ok(Presented::Shown)
    }
}

impl Drop for Swapchain {
    fn drop(&mut self) {
        // Everything is in use until the device is idle; the fields then drop in order.
        let _ = self.ctx.wait_idle();
    }
}
