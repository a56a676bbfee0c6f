//! Readback: copy the RGBA8 output into a host-visible buffer for PNG screenshots and tests.
//!
//! Reads: output image. Writes: readback buffer (then made visible to the host).

use super::graph::{buffer, image, FrameRecorder, Use};
use super::targets::Targets;
use anyhow::Result;
use ash::vk;

pub fn add(frame: &mut FrameRecorder, targets: &Targets) -> Result<()> {
    let uses = [image(&targets.output, Use::TransferSrc), buffer(&targets.readback, Use::TransferDst)];
    frame.pass("readback", &uses, |ctx, cmd| {
        let region = vk::BufferImageCopy::default()
            .image_subresource(
                vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1),
            )
            .image_extent(targets.output.extent);
        // SAFETY: `cmd` is recording; the image is in TRANSFER_SRC and the buffer holds it.
        unsafe { ctx.device.cmd_copy_image_to_buffer(
            cmd,
            targets.output.raw,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            targets.readback.raw,
            &[region],
        ) };
    })?;
    frame.barrier(&[buffer(&targets.readback, Use::HostRead), buffer(&targets.counters, Use::HostRead)])
}
