//! Clear: the frame's colour target (transparent black), depth (1, far) and, with meshes,
//! the mesh layer (transparent) before any pass draws into them.
//!
//! Writes: colour target, depth, mesh layer.

use super::graph::{image, FrameRecorder, Use};
use super::targets::Targets;
use anyhow::Result;
use ash::vk;

pub fn add(frame: &mut FrameRecorder, targets: &Targets, meshes: bool) -> Result<()> {
    let mut uses = vec![image(&targets.color, Use::TransferDst), image(&targets.depth, Use::TransferDst)];
    if meshes {
        uses.push(image(&targets.mesh_color, Use::TransferDst));
    }
    frame.pass("clear", &uses, |ctx, cmd| {
        let color = vk::ClearColorValue { float32: [0.0; 4] };
        let depth = vk::ClearDepthStencilValue { depth: 1.0, stencil: 0 };
        let color_range = crate::gpu::memory::full_range(vk::ImageAspectFlags::COLOR);
        let depth_range = crate::gpu::memory::full_range(vk::ImageAspectFlags::DEPTH);
        let dst = vk::ImageLayout::TRANSFER_DST_OPTIMAL;
        // SAFETY: `cmd` is recording; every image cleared is in TRANSFER_DST (declared above).
        unsafe {
            ctx.device.cmd_clear_color_image(cmd, targets.color.raw, dst, &color, &[color_range]);
            if meshes {
                ctx.device.cmd_clear_color_image(cmd, targets.mesh_color.raw, dst, &color, &[color_range]);
            }
            ctx.device.cmd_clear_depth_stencil_image(cmd, targets.depth.raw, dst, &depth, &[depth_range]);
        }
    })
}
