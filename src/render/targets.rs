//! The frame's images: a linear premultiplied hair colour target, depth, the sRGB output
//! and its host-visible readback copy. Sized to the view.

use super::raymarch_scale;
use crate::gpu::{Buffer, GpuContext, Image};
use crate::shader_interface::frame_counter;
use anyhow::Result;
use ash::vk;
use gpu_allocator::MemoryLocation;

pub const COLOR_FORMAT: vk::Format = vk::Format::R16G16B16A16_SFLOAT;
pub const DEPTH_FORMAT: vk::Format = vk::Format::D32_SFLOAT;
pub const OUTPUT_FORMAT: vk::Format = vk::Format::R8G8B8A8_UNORM;
pub const OCCLUSION_FORMAT: vk::Format = vk::Format::R32_SFLOAT;
/// The coarse raymarch's depth (shaders/raymarch/raymarch_coarse.frag's second output).
pub const COARSE_DEPTH_FORMAT: vk::Format = vk::Format::R32_SFLOAT;

/// Occlusion texels along a side of `pixels` pixels.
pub fn occlusion_side(pixels: u32) -> u32 {
    pixels.div_ceil(crate::shader_interface::OCCLUSION_TILE)
}

pub struct Targets {
    pub width: u32,
    pub height: u32,
    /// Hair over transparent black, premultiplied, linear.
    pub color: Image,
    pub depth: Image,
    /// sRGB-encoded RGBA8 after compositing over the background.
    pub output: Image,
    /// The meshes' opaque colour (alpha 1 where one drew); 1x1 and unused without meshes.
    pub mesh_color: Image,
    /// The coarse raymarch's premultiplied colour, one texel per `COARSE_SCALE`² pixels
    /// (render/raymarch_scale.rs); the composite upsamples it.
    pub coarse_raymarch: Image,
    /// Beside it, for a copy marched coarse into the linked list: the depth where its light is
    /// half stopped (shaders/raymarch/coarse_link.comp).
    pub coarse_depth: Image,
    /// Occlusion culling's depth maps, one texel per `OCCLUSION_TILE`² pixels: as marched,
    /// and dilated for the compute rasterizer (render/occlusion.rs).
    pub occlusion_raw: Image,
    pub occlusion_depth: Image,
    pub readback: Buffer,
    /// Small host-visible counters written by the composite pass (hair pixels).
    pub counters: Buffer,
}

impl Targets {
    pub fn new(ctx: &GpuContext, width: u32, height: u32, meshes: bool) -> Result<Targets> {
        let extent = vk::Extent3D { width, height, depth: 1 };
        let color = Image::new(
            ctx,
            "hair color",
            extent,
            COLOR_FORMAT,
            vk::ImageUsageFlags::COLOR_ATTACHMENT
                | vk::ImageUsageFlags::STORAGE
                | vk::ImageUsageFlags::SAMPLED
                | vk::ImageUsageFlags::TRANSFER_DST,
        )?;
        let depth = Image::new(
            ctx,
            "depth",
            extent,
            DEPTH_FORMAT,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST,
        )?;
        let output = Image::new(
            ctx,
            "output",
            extent,
            OUTPUT_FORMAT,
            // Transfer destination: images made on the host (the reference) are uploaded.
            vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_SRC | vk::ImageUsageFlags::TRANSFER_DST,
        )?;
        let mesh_extent = if meshes { extent } else { vk::Extent3D { width: 1, height: 1, depth: 1 } };
        let mesh_color = Image::new(
            ctx,
            "mesh color",
            mesh_extent,
            COLOR_FORMAT,
            vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::STORAGE | vk::ImageUsageFlags::TRANSFER_DST,
        )?;
        let coarse_extent = vk::Extent3D { width: raymarch_scale::coarse_side(width), height: raymarch_scale::coarse_side(height), depth: 1 };
        let coarse_raymarch = Image::new(ctx, "coarse raymarch", coarse_extent, COLOR_FORMAT, vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::STORAGE)?;
        let coarse_depth = Image::new(ctx, "coarse raymarch depth", coarse_extent, COARSE_DEPTH_FORMAT, vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::STORAGE)?;
        let occlusion_extent = vk::Extent3D { width: occlusion_side(width), height: occlusion_side(height), depth: 1 };
        let occlusion_raw = Image::new(ctx, "occlusion raw", occlusion_extent, OCCLUSION_FORMAT, vk::ImageUsageFlags::STORAGE)?;
        // One texel more per side: the squares between the raw map's ray centres, and the
        // half squares along the edges (occlusion_dilate.comp).
        let corners = vk::Extent3D { width: occlusion_extent.width + 1, height: occlusion_extent.height + 1, depth: 1 };
        let occlusion_depth = Image::new(ctx, "occlusion depth", corners, OCCLUSION_FORMAT, vk::ImageUsageFlags::STORAGE)?;
        let readback = Buffer::new(
            ctx,
            "readback",
            width as u64 * height as u64 * 4,
            // Also the staging buffer of `upload`.
            vk::BufferUsageFlags::TRANSFER_DST | vk::BufferUsageFlags::TRANSFER_SRC,
            MemoryLocation::GpuToCpu,
        )?;
        let counters = Buffer::new(ctx, "counters", 4 * frame_counter::SLOTS as u64, vk::BufferUsageFlags::STORAGE_BUFFER, MemoryLocation::GpuToCpu)?;
        Ok(Targets { width, height, color, depth, output, mesh_color, coarse_raymarch, coarse_depth, occlusion_raw, occlusion_depth, readback, counters })
    }

    pub fn extent(&self) -> vk::Extent2D {
        vk::Extent2D { width: self.width, height: self.height }
    }

    pub fn coarse_extent(&self) -> vk::Extent2D {
        vk::Extent2D { width: raymarch_scale::coarse_side(self.width), height: raymarch_scale::coarse_side(self.height) }
    }

    pub fn memory(&self) -> Vec<(&'static str, u64)> {
        vec![
            ("color_target", self.color.bytes),
            ("depth_target", self.depth.bytes),
            ("output_image", self.output.bytes),
            ("mesh_color", self.mesh_color.bytes),
            ("coarse_raymarch", self.coarse_raymarch.bytes + self.coarse_depth.bytes),
            ("occlusion_depth", self.occlusion_raw.bytes + self.occlusion_depth.bytes),
            ("readback_buffer", self.readback.size),
        ]
    }
}
