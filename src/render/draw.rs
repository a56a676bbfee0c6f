//! Small recording helpers the raster passes share.

use ash::vk;

/// Viewport and scissor covering `extent` (depth 0..1).
pub fn set_viewport(device: &ash::Device, cmd: vk::CommandBuffer, extent: vk::Extent2D) {
    set_viewport_scissor(device, cmd, extent, vk::Rect2D { offset: vk::Offset2D::default(), extent });
}

/// A viewport covering `extent`, drawing only inside `scissor` (a screen tile).
pub fn set_viewport_scissor(device: &ash::Device, cmd: vk::CommandBuffer, extent: vk::Extent2D, scissor: vk::Rect2D) {
    let viewport = vk::Viewport { x: 0.0, y: 0.0, width: extent.width as f32, height: extent.height as f32, min_depth: 0.0, max_depth: 1.0 };
    // SAFETY: `cmd` is recording inside a rendering scope (callers begin one first).
    unsafe {
        device.cmd_set_viewport(cmd, 0, &[viewport]);
        device.cmd_set_scissor(cmd, 0, &[scissor]);
    }
}

/// Tile `index` of `count` horizontal bands covering a `width` x `height` view.
pub fn tile_rect(index: u32, count: u32, width: u32, height: u32) -> vk::Rect2D {
    let count = count.clamp(1, height.max(1));
    let y0 = height * index / count;
    let y1 = height * (index + 1) / count;
    vk::Rect2D { offset: vk::Offset2D { x: 0, y: y0 as i32 }, extent: vk::Extent2D { width, height: y1 - y0 } }
}
