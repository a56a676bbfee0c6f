//! Upload: an RGBA8 image made on the host (the reference renderer's) into the output image,
//! through the host-visible readback buffer, so the viewer presents it like a GPU frame.
//!
//! Reads: readback buffer (written by the host before the submission). Writes: output image.

use super::graph::{buffer, image, FrameRecorder, Use};
use super::targets::Targets;
use anyhow::Result;
use ash::vk;

pub fn add(frame: &mut FrameRecorder, targets: &Targets) -> Result<()> {
    let uses = [buffer(&targets.readback, Use::TransferSrc), image(&targets.output, Use::TransferDst)];
    frame.pass("upload", &uses, |ctx, cmd| {
        let region = vk::BufferImageCopy::default()
            .image_subresource(vk::ImageSubresourceLayers::default().aspect_mask(vk::ImageAspectFlags::COLOR).layer_count(1))
            .image_extent(targets.output.extent);
        // SAFETY: `cmd` is recording; the buffer holds the whole image and the image is in
        // TRANSFER_DST (the pass's declared use). Host writes before the submission are visible
        // to it without a barrier (vkQueueSubmit's host-write guarantee).
        unsafe {
            ctx.device.cmd_copy_buffer_to_image(cmd, targets.readback.raw, targets.output.raw, vk::ImageLayout::TRANSFER_DST_OPTIMAL, &[region])
        };
    })
}
