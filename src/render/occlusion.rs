//! Occlusion culling for the compute rasterizer (`occlusion_culling`): dense hair hides most
//! of itself (a pixel of the default view holds about 100 layers of alpha 0.5, and after a
//! dozen nothing behind shows), yet every fragment was lit, shaded, linked and sorted. Before
//! the strands, one view ray per `OCCLUSION_TILE`² pixels marches the first rasterized copy's
//! hair volume (already built for AO or volume shadows) and finds the depth where the drawn
//! strands' expected optical depth makes what lies behind invisible
//! (shaders/strands/occlusion_march.comp); each pixel then reads the farthest of the four
//! rays around it and the rings of rays a voxel on screen adds (occlusion_dilate.comp). The
//! rasterizer drops a pixel behind that depth before shading or linking it. The map is a
//! function of the volume and the camera, so the image stays deterministic. Both steps cover
//! only the part of the map that the hair's screen rect (`screen_rect.rs`) reads, with the
//! dilation's reach around it: the rest of the view holds no fragment to test.
//!
//! Reads: frame uniforms, instances, density, moments and occupancy. Writes: the occlusion
//! depth maps.

use super::graph::{buffer, image, FrameRecorder, Stage, Use};
use super::strand_lod::StrandLod;
use super::targets::Targets;
use super::uniforms::FrameUniforms;
use super::volume::{VolumeResources, VolumeSamplers};
use crate::gpu::pipeline;
use crate::gpu::{Buffer, DescriptorSet, GpuContext, Pipeline, PipelineLayout, Shader};
use crate::shader_interface::binding;
use anyhow::Result;
use ash::vk;
use bytemuck::{Pod, Zeroable};

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct MarchPush {
    inverse_view_proj: [f32; 16],
    /// x: `drawn_share`, y: `HIDDEN_OPTICAL_DEPTH`, z: `rings`; w unused.
    params: [f32; 4],
    /// xy: the first raw texel the march writes; zw: the first texel the dilation writes.
    origins: [u32; 4],
}

/// One frame's culling: the frame's `view_proj`, the drawn strands' `share` (`drawn_share`),
/// the dilation's `rings` (`rings`), and the pixels the hair can reach (None: all).
pub struct Culling {
    pub view_proj: [f32; 16],
    pub share: f32,
    pub rings: u32,
    pub hair: Option<vk::Rect2D>,
}

/// What the occlusion depth was last marched from (`Renderer::occlusion_drawn`): a still frame
/// with the same key keeps the map and runs no march (8–20 ms of the default view's frame on
/// lavapipe). The march reads the style's frame uniforms without the clock
/// (`style::lighting_inputs`: camera, volume grid, shading), its first copy's entry, the
/// culling's share, rings and pixels, and the volume, which the caller checks was not rebuilt.
#[derive(Clone)]
pub struct OcclusionKey {
    pub style: usize,
    pub uniforms: FrameUniforms,
    pub first_copy: [f32; 4],
    pub share: f32,
    pub rings: u32,
    pub hair: Option<[i32; 4]>,
}

impl OcclusionKey {
    pub fn new(style: usize, uniforms: &FrameUniforms, first_copy: [f32; 4], culling: &Culling) -> OcclusionKey {
        let hair = culling.hair.map(|r| [r.offset.x, r.offset.y, r.extent.width as i32, r.extent.height as i32]);
        OcclusionKey { style, uniforms: super::style::lighting_inputs(uniforms), first_copy, share: culling.share, rings: culling.rings, hair }
    }
}

impl PartialEq for OcclusionKey {
    fn eq(&self, other: &OcclusionKey) -> bool {
        self.style == other.style
            && bytemuck::bytes_of(&self.uniforms) == bytemuck::bytes_of(&other.uniforms)
            && self.first_copy.map(f32::to_bits) == other.first_copy.map(f32::to_bits)
            && self.share.to_bits() == other.share.to_bits()
            && self.rings == other.rings
            && self.hair == other.hair
    }
}

/// Texels `[x0, x1) × [y0, y1)` of a map of `OCCLUSION_TILE`-pixel texels (at most `size`)
/// that pixels `rect` read, grown by `margin` texels.
fn texels(rect: Option<vk::Rect2D>, margin: u32, size: vk::Extent3D) -> [u32; 4] {
    let Some(r) = rect else { return [0, 0, size.width, size.height] };
    let tile = crate::shader_interface::OCCLUSION_TILE;
    let lo = |p: i32| (p.max(0) as u32 / tile).saturating_sub(margin);
    let hi = |p: i32, limit: u32| ((p.max(0) as u32).div_ceil(tile) + margin).min(limit);
    let (x0, y0) = (lo(r.offset.x).min(size.width), lo(r.offset.y).min(size.height));
    let (x1, y1) = (hi(r.offset.x + r.extent.width as i32, size.width), hi(r.offset.y + r.extent.height as i32, size.height));
    [x0, y0, x1.max(x0), y1.max(y0)]
}

/// The optical depth behind which a fragment is culled: twice the 6.2 that leaves 1/510 of
/// the light (half an 8-bit step), behind which a fragment could change its pixel by less
/// than that were the volume's estimate exact. The factor 2 is the margin for where a pixel's
/// own strands are sparser than the volume's mean over a voxel says. Measured on the default
/// view, the ponytail and the bear at 8 radii: FLIP against the reference within 0.00004 of
/// the unculled frame's, every pixel within one 8-bit step (README "Measured: occlusion
/// culling").
pub const HIDDEN_OPTICAL_DEPTH: f32 = 12.5;

/// Is culling worth its march for hair of `layers` mean strand layers per covered pixel
/// (every strand) at `hair_alpha`, of which the drawn strands keep `share`? Only where the
/// mean pixel's optical depth reaches `HIDDEN_OPTICAL_DEPTH`: thinner hair hides little (the
/// ponytail at 2 radii, 5: its march took 130 ms on lavapipe to cull 14% of the fragments).
pub fn worth_culling(layers: f32, hair_alpha: f32, share: f32) -> bool {
    layers * hair_alpha * share >= HIDDEN_OPTICAL_DEPTH
}

/// Rings of rays the dilation adds around the four about a pixel: a voxel on screen, the
/// reach of the volume's trilinear filter past the hair's edge. None past `MAX_RINGS`: a
/// voxel that large on screen (a coarse volume close up) leaves too little to cull.
pub fn rings(voxel_pixels: f32) -> Option<u32> {
    let rings = (voxel_pixels.max(0.0) / crate::shader_interface::OCCLUSION_TILE as f32).ceil();
    (rings <= MAX_RINGS as f32).then_some(rings as u32)
}

/// The most rings of rays the dilation reads (a 10x10 neighbourhood of rays).
pub const MAX_RINGS: u32 = 4;

pub struct OcclusionPass {
    march: Pipeline,
    dilate: Pipeline,
    descriptors: DescriptorSet,
}

/// The share of the whole set's optical depth the drawn strands keep: a strand kept with
/// probability r at opacity α' stops r·α' of a ray that crosses its place, where every strand
/// at α stops α. The rule is evaluated at the mean density (factor 1); where the level of
/// detail thins harder the hair is denser by as much, which the march's margin covers.
pub fn drawn_share(level: &StrandLod, hair_alpha: f32) -> f32 {
    if hair_alpha <= 0.0 {
        return 0.0;
    }
    level.kept(1.0) * level.alpha(hair_alpha, 1.0) / hair_alpha
}

impl OcclusionPass {
    pub fn new(ctx: &GpuContext, uniforms: &Buffer, instances: &Buffer, volume: &VolumeResources, samplers: &VolumeSamplers, targets: &Targets) -> Result<OcclusionPass> {
        let march_shader = Shader::load("strands/occlusion_march.comp")?;
        let dilate_shader = Shader::load("strands/occlusion_dilate.comp")?;
        let descriptors = DescriptorSet::for_shaders(ctx, &[&march_shader, &dilate_shader])?;
        descriptors.bind_buffer(binding::FRAME, uniforms)?;
        descriptors.bind_buffer(binding::INSTANCES, instances)?;
        descriptors.bind_storage_image(binding::OCCLUSION_RAW, &targets.occlusion_raw)?;
        descriptors.bind_storage_image(binding::OCCLUSION_DEPTH, &targets.occlusion_depth)?;
        volume.bind_sampled(&descriptors, samplers)?;
        descriptors.bind_sampled(binding::OCCUPANCY, &volume.occupancy, ctx.nearest_sampler())?;
        descriptors.check_complete("occlusion")?;
        let layout = PipelineLayout::new(ctx, &descriptors, std::mem::size_of::<MarchPush>() as u32, vk::ShaderStageFlags::COMPUTE)?;
        let march = pipeline::compute(ctx, &march_shader, &layout)?;
        let dilate = pipeline::compute(ctx, &dilate_shader, &layout)?;
        Ok(OcclusionPass { march, dilate, descriptors })
    }

    pub fn bind_volume(&self, ctx: &GpuContext, volume: &VolumeResources, samplers: &VolumeSamplers) -> Result<()> {
        volume.bind_sampled(&self.descriptors, samplers)?;
        self.descriptors.bind_sampled(binding::OCCUPANCY, &volume.occupancy, ctx.nearest_sampler())
    }

    pub fn bind_instances(&self, instances: &Buffer) -> Result<()> {
        self.descriptors.bind_buffer(binding::INSTANCES, instances)
    }

    /// Both steps, for the style whose first rasterized copy the uniforms and instances
    /// describe.
    pub fn add(&self, frame: &mut FrameRecorder, targets: &Targets, uniforms: &Buffer, instances: &Buffer, volume: &VolumeResources, culling: &Culling) -> Result<()> {
        // A pixel p reads depth texel (p + TILE / 2) / TILE: the texels under the rect and one
        // more. Depth texel t takes raw texels t - 1 - rings ..= t + rings.
        let depth = texels(culling.hair, 1, targets.occlusion_depth.extent);
        let raw = texels(culling.hair, 3 + culling.rings, targets.occlusion_raw.extent);
        let push = MarchPush {
            inverse_view_proj: glam::Mat4::from_cols_array(&culling.view_proj).inverse().to_cols_array(),
            params: [culling.share, HIDDEN_OPTICAL_DEPTH, culling.rings as f32, 0.0],
            origins: [raw[0], raw[1], depth[0], depth[1]],
        };
        frame.begin_pass("occlusion")?;
        let march_uses = [
            buffer(uniforms, Use::StorageRead(Stage::Compute)),
            buffer(instances, Use::StorageRead(Stage::Compute)),
            image(&volume.density, Use::Sampled(Stage::Compute)),
            image(&volume.moments_a, Use::Sampled(Stage::Compute)),
            image(&volume.moments_b, Use::Sampled(Stage::Compute)),
            image(&volume.occupancy, Use::Sampled(Stage::Compute)),
            image(&targets.occlusion_raw, Use::StorageWrite(Stage::Compute)),
        ];
        frame.step(&march_uses, |ctx, cmd| {
            self.march.bind(ctx, cmd, &self.descriptors);
            self.march.push(ctx, cmd, bytemuck::bytes_of(&push));
            self.march.dispatch(ctx, cmd, [(raw[2] - raw[0]).max(1), (raw[3] - raw[1]).max(1), 1]);
        })?;
        let dilate_uses = [
            image(&targets.occlusion_raw, Use::StorageRead(Stage::Compute)),
            image(&targets.occlusion_depth, Use::StorageWrite(Stage::Compute)),
        ];
        frame.step(&dilate_uses, |ctx, cmd| {
            self.dilate.bind(ctx, cmd, &self.descriptors);
            self.dilate.dispatch(ctx, cmd, [(depth[2] - depth[0]).max(1), (depth[3] - depth[1]).max(1), 1]);
        })?;
        frame.end_pass()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_drawn_share_is_what_the_kept_strands_stop() {
        assert_eq!(drawn_share(&StrandLod::ALL, 0.5), 1.0);
        // A quarter kept at 1 - (1 - 0.5)^4 = 0.9375: they stop 0.25 x 0.9375 of what all
        // strands at 0.5 stop.
        let quarter = StrandLod { target: 0.25, layers: 100.0 };
        assert!((drawn_share(&quarter, 0.5) - 0.25 * 0.9375 / 0.5).abs() < 1e-6);
        assert_eq!(drawn_share(&quarter, 0.0), 0.0);
    }

    #[test]
    fn culling_runs_where_the_mean_pixel_hides_what_is_behind() {
        // 25 layers of alpha 0.5: an optical depth of 12.5.
        assert!(worth_culling(25.0, 0.5, 1.0));
        assert!(!worth_culling(24.0, 0.5, 1.0));
        assert!(!worth_culling(100.0, 0.5, 0.2));
    }

    #[test]
    fn the_maps_cover_the_texels_the_hair_rect_reads_and_their_reach() {
        let size = vk::Extent3D { width: 320, height: 180, depth: 1 };
        assert_eq!(texels(None, 2, size), [0, 0, 320, 180]);
        let rect = vk::Rect2D { offset: vk::Offset2D { x: 478, y: 128 }, extent: vk::Extent2D { width: 332, height: 500 } };
        let [x0, y0, x1, y1] = texels(Some(rect), 1, size);
        // Every pixel of the rect reads depth texel (p + 2) / 4, inside the region.
        for (p, lo, hi) in [(478, x0, x1), (478 + 331, x0, x1), (128, y0, y1), (128 + 499, y0, y1)] {
            let t = (p + crate::shader_interface::OCCLUSION_TILE / 2) / crate::shader_interface::OCCLUSION_TILE;
            assert!((lo..hi).contains(&t), "pixel {p}: texel {t} outside {lo}..{hi}");
        }
        assert_eq!([x0, y0, x1, y1], [118, 31, 204, 158]);
        // Grown by the dilation's reach, clamped to the map.
        assert_eq!(texels(Some(rect), 7, size), [112, 25, 210, 164]);
        let corner = vk::Rect2D { offset: vk::Offset2D { x: 0, y: 0 }, extent: vk::Extent2D { width: 1280, height: 720 } };
        assert_eq!(texels(Some(corner), 3, size), [0, 0, 320, 180]);
    }

    #[test]
    fn the_dilation_spans_a_voxel_on_screen_or_culling_stops() {
        assert_eq!(rings(0.5), Some(1));
        assert_eq!(rings(4.0), Some(1));
        assert_eq!(rings(4.1), Some(2));
        assert_eq!(rings(16.0), Some(MAX_RINGS));
        assert_eq!(rings(16.1), None);
    }
}
