//! A window's surface and swapchain: creation and recreation, acquire, and a present that
//! blits the renderer's (already sRGB-encoded) output image into the swapchain image.
//!
//! One frame in flight: the present submission is waited on with a fence before `present`
//! returns, so the command buffer and the acquire semaphore are free for the next frame.

use super::GpuContext;
use anyhow::{bail, Context as _, Result};
use ash::vk;
use raw_window_handle::{RawDisplayHandle, RawWindowHandle};
use std::ffi::{CStr, CString};
use std::sync::Arc;

/// Instance extensions a surface for this display needs.
pub fn required_instance_extensions(display: RawDisplayHandle) -> Result<Vec<CString>> {
    let names = ash_window::enumerate_required_extensions(display).context("no Vulkan surface support for this display")?;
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

pub struct Swapchain {
    ctx: Arc<GpuContext>,
    surface_loader: ash::khr::surface::Instance,
    loader: ash::khr::swapchain::Device,
    surface: vk::SurfaceKHR,
    swapchain: vk::SwapchainKHR,
    images: Vec<vk::Image>,
    /// One per image, when the images can be colour attachments (for an overlay).
    views: Vec<vk::ImageView>,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    pub present_mode: vk::PresentModeKHR,
    vsync: bool,
    /// Signalled by acquire, waited on by the blit.
    acquired: vk::Semaphore,
    /// One per swapchain image: signalled by the blit, waited on by the presentation engine.
    blitted: Vec<vk::Semaphore>,
    fence: vk::Fence,
    cmd: vk::CommandBuffer,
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
        let surface = unsafe { ash_window::create_surface(&ctx.entry, &ctx.instance, display, window, None) }
            .context("cannot create a Vulkan surface for the window")?;
        let supported = unsafe {
            surface_loader.get_physical_device_surface_support(ctx.physical_device, ctx.queue_family, surface)
        };
        if !matches!(supported, Ok(true)) {
            unsafe { surface_loader.destroy_surface(surface, None) };
            bail!("{} cannot present to this window from its graphics queue", ctx.device_name);
        }
        let loader = ash::khr::swapchain::Device::new(&ctx.instance, &ctx.device);
        let device = &ctx.device;
        let (acquired, fence, cmd) = unsafe {
            (
                device.create_semaphore(&vk::SemaphoreCreateInfo::default(), None)?,
                device.create_fence(&vk::FenceCreateInfo::default(), None)?,
                ctx.allocate_command_buffer()?,
            )
        };
        let mut chain = Swapchain {
            ctx: ctx.clone(),
            surface_loader,
            loader,
            surface,
            swapchain: vk::SwapchainKHR::null(),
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
        };
        chain.recreate(size)?;
        Ok(chain)
    }

    /// (Re)build the swapchain for a window of `size`. A window without area leaves no
    /// swapchain (extent 0x0) until a later call with a real size.
    pub fn recreate(&mut self, size: (u32, u32)) -> Result<()> {
        let ctx = self.ctx.clone();
        unsafe { ctx.device.device_wait_idle()? };
        let pd = ctx.physical_device;
        let caps = unsafe { self.surface_loader.get_physical_device_surface_capabilities(pd, self.surface)? };
        let extent = if caps.current_extent.width != u32::MAX {
            caps.current_extent
        } else {
            vk::Extent2D {
                width: size.0.clamp(caps.min_image_extent.width, caps.max_image_extent.width),
                height: size.1.clamp(caps.min_image_extent.height, caps.max_image_extent.height),
            }
        };
        let old = std::mem::replace(&mut self.swapchain, vk::SwapchainKHR::null());
        self.destroy_images_and_semaphores();
        if extent.width == 0 || extent.height == 0 {
            if old != vk::SwapchainKHR::null() {
                unsafe { self.loader.destroy_swapchain(old, None) };
            }
            self.extent = extent;
            return Ok(());
        }
        if !caps.supported_usage_flags.contains(vk::ImageUsageFlags::TRANSFER_DST) {
            bail!("the window's swapchain images cannot be blitted to (no TRANSFER_DST usage)");
        }

        let formats = unsafe { self.surface_loader.get_physical_device_surface_formats(pd, self.surface)? };
        // UNORM: the output image is sRGB-encoded already; an _SRGB format would encode twice.
        let format = [vk::Format::B8G8R8A8_UNORM, vk::Format::R8G8B8A8_UNORM]
            .into_iter()
            .find_map(|want| formats.iter().find(|f| f.format == want).copied())
            .with_context(|| format!("the window offers no B8G8R8A8_UNORM or R8G8B8A8_UNORM format ({formats:?})"))?;
        let modes = unsafe { self.surface_loader.get_physical_device_surface_present_modes(pd, self.surface)? };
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
            .surface(self.surface)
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
            .old_swapchain(old);
        let created = unsafe { self.loader.create_swapchain(&info, None) };
        if old != vk::SwapchainKHR::null() {
            unsafe { self.loader.destroy_swapchain(old, None) };
        }
        self.swapchain = created.context("cannot create the swapchain")?;
        self.images = unsafe { self.loader.get_swapchain_images(self.swapchain)? };
        for &image in &self.images {
            let semaphore = unsafe { ctx.device.create_semaphore(&vk::SemaphoreCreateInfo::default(), None)? };
            self.blitted.push(semaphore);
            if usage.contains(vk::ImageUsageFlags::COLOR_ATTACHMENT) {
                let info = vk::ImageViewCreateInfo::default()
                    .image(image)
                    .view_type(vk::ImageViewType::TYPE_2D)
                    .format(format.format)
                    .subresource_range(crate::gpu::memory::full_range(vk::ImageAspectFlags::COLOR));
                self.views.push(unsafe { ctx.device.create_image_view(&info, None)? });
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

    fn destroy_images_and_semaphores(&mut self) {
        self.images.clear();
        for view in self.views.drain(..) {
            unsafe { self.ctx.device.destroy_image_view(view, None) };
        }
        for semaphore in self.blitted.drain(..) {
            unsafe { self.ctx.device.destroy_semaphore(semaphore, None) };
        }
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
        if self.swapchain == vk::SwapchainKHR::null() {
            if size.0 == 0 || size.1 == 0 {
                return Ok(Presented::Skipped);
            }
            self.recreate(size)?;
            return Ok(if self.swapchain == vk::SwapchainKHR::null() { Presented::Skipped } else { Presented::Recreated });
        }
        let acquired = unsafe {
            self.loader.acquire_next_image(self.swapchain, u64::MAX, self.acquired, vk::Fence::null())
        };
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
        let cmd = self.cmd;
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
                .image_view(self.views[index as usize])
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::LOAD)
                .store_op(vk::AttachmentStoreOp::STORE)];
            let rendering = vk::RenderingInfo::default()
                .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: self.extent })
                .layer_count(1)
                .color_attachments(&attachments);
            unsafe {
                device.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().image_memory_barriers(&[to_attachment]));
                device.cmd_begin_rendering(cmd, &rendering);
            }
            let drawn = draw(cmd, self.extent);
            unsafe { device.cmd_end_rendering(cmd) };
            if let Err(e) = drawn {
                unsafe { device.end_command_buffer(cmd)? };
                return Err(e.context("recording the overlay"));
            }
        }
        unsafe {
            device.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().image_memory_barriers(&[to_present]));
            device.end_command_buffer(cmd)?;
        }
        let blitted = self.blitted[index as usize];
        let waits = [vk::SemaphoreSubmitInfo::default()
            .semaphore(self.acquired)
            .stage_mask(vk::PipelineStageFlags2::ALL_TRANSFER)];
        let signals = [vk::SemaphoreSubmitInfo::default()
            .semaphore(blitted)
            .stage_mask(vk::PipelineStageFlags2::ALL_COMMANDS)];
        let cmds = [vk::CommandBufferSubmitInfo::default().command_buffer(cmd)];
        let submit = vk::SubmitInfo2::default()
            .wait_semaphore_infos(&waits)
            .command_buffer_infos(&cmds)
            .signal_semaphore_infos(&signals);
        unsafe { device.queue_submit2(self.ctx.queue, &[submit], self.fence) }.context("cannot submit the present blit")?;

        let swapchains = [self.swapchain];
        let indices = [index];
        let wait = [blitted];
        let info = vk::PresentInfoKHR::default().wait_semaphores(&wait).swapchains(&swapchains).image_indices(&indices);
        let presented = unsafe { self.loader.queue_present(self.ctx.queue, &info) };
        let waited = unsafe {
            let r = device.wait_for_fences(&[self.fence], true, u64::MAX);
            r.and_then(|_| device.reset_fences(&[self.fence]))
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
        let ctx = self.ctx.clone();
        unsafe {
            let _ = ctx.device.device_wait_idle();
            self.destroy_images_and_semaphores();
            if self.swapchain != vk::SwapchainKHR::null() {
                self.loader.destroy_swapchain(self.swapchain, None);
            }
            ctx.device.destroy_semaphore(self.acquired, None);
            ctx.device.destroy_fence(self.fence, None);
            ctx.device.free_command_buffers(ctx.command_pool, &[self.cmd]);
            self.surface_loader.destroy_surface(self.surface, None);
        }
    }
}
