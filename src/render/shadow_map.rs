//! Shadow map: the strands from the light, depth only, for approximate deep shadows. One map
//! per frame (`ShadowMap`); every hair style draws into it (and so do the meshes, see
//! `meshes.rs`), so styles and meshes shadow each other.
//!
//! Reads: frame uniforms, hair positions, colours and indices, instances. Writes: the shadow map
//! (cleared to 1 by the first draw of the frame). A frame whose hair, light, copies and
//! subsets are those the map was last drawn from keeps it (`ShadowKey`): still hair under a
//! still light is drawn into it once per subset.

use super::camera::LIGHT_BOX_MARGIN;
use super::draw::set_viewport;
use super::geometry::HairGeometry;
use super::graph::{buffer, image, FrameRecorder, Stage, Use};
use crate::gpu::pipeline::{self, GraphicsDesc};
use crate::gpu::{Buffer, DescriptorSet, GpuContext, Image, Owned, Pipeline, PipelineLayout, Shader};
use crate::settings::RenderSettings;
use crate::shader_interface::binding;
use anyhow::Result;
use ash::vk;

pub const SHADOW_FORMAT: vk::Format = vk::Format::D32_SFLOAT;

/// Texels wide a style's strands are drawn into a shadow map covering a sphere of
/// `light_radius`: their world width `strand_world` (renderer::strand_world_width: the
/// thickest × `thickness_scale`, or in pixel mode the pixel's width at the hair's centre) over
/// the texel's, as the rasterizer, the volume and the reference see them; at least the one
/// texel a line covers. The first occluder is then found where a strand really is: a fixed two
/// texels in pixel mode were twice the strands' width at 2 radii (ponytail: 14% too dark with
/// shadows alone) and half of it at 8 (45% too bright). shadow_map.frag draws a faded or
/// translucent strand into its share of those texels.
pub fn line_width(ctx: &GpuContext, settings: &RenderSettings, strand_world: f32, light_radius: f32) -> f32 {
    if !ctx.wide_lines {
        return 1.0;
    }
    let texel = 2.0 * light_radius * LIGHT_BOX_MARGIN / settings.shadow_map_size as f32;
    let texels = (strand_world / texel).round().max(1.0);
    texels.clamp(ctx.line_width_range[0], ctx.line_width_range[1])
}

/// What one style drew into the shadow map: the light's view-projection (the one uniform
/// `shadow_map.vert` and `mesh_shadow.vert` read), the offsets of the copies drawn, the
/// indices per copy and the line width. The camera is not in it: an orbit that keeps the
/// subsets keeps the map.
#[derive(Clone, PartialEq)]
pub struct ShadowStyleKey {
    pub light_view_proj: [f32; 16],
    pub offsets: Vec<[f32; 3]>,
    pub indices: u32,
    pub line_width: f32,
}

impl ShadowStyleKey {
    /// The offsets of the copies in `ranges` (first, count) of the instance `entries`.
    pub fn drawn_offsets(entries: &[[f32; 4]], ranges: [(u32, u32); 2]) -> Vec<[f32; 3]> {
        ranges.iter().flat_map(|&(first, count)| &entries[first as usize..(first + count) as usize]).map(|e| [e[0], e[1], e[2]]).collect()
    }
}

/// What the whole map was drawn from: the map itself, the meshes' light (the first style's
/// uniforms; their copies change only with a rebuild, which drops the key) and every style's
/// draw.
#[derive(Clone, PartialEq)]
pub struct ShadowKey {
    pub map: vk::Image,
    pub mesh_light_view_proj: [f32; 16],
    pub styles: Vec<ShadowStyleKey>,
}

/// The light's depth map and the sampler the ADSM lookups use.
pub struct ShadowMap {
    pub map: Image,
    sampler: Owned<vk::Sampler>,
}

impl ShadowMap {
    pub fn new(ctx: &GpuContext, size: u32) -> Result<ShadowMap> {
        let map = Image::new(
            ctx,
            "shadow map",
            vk::Extent3D { width: size, height: size, depth: 1 },
            SHADOW_FORMAT,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT | vk::ImageUsageFlags::SAMPLED,
        )?;
        // Nearest taps: the ADSM filter does its own (Gaussian) filtering; outside the map is lit.
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(vk::Filter::NEAREST)
            .min_filter(vk::Filter::NEAREST)
            .address_mode_u(vk::SamplerAddressMode::CLAMP_TO_BORDER)
            .address_mode_v(vk::SamplerAddressMode::CLAMP_TO_BORDER)
            .border_color(vk::BorderColor::FLOAT_OPAQUE_WHITE);
        // SAFETY: a valid create info.
        let sampler = Owned::create(&ctx.shared, "the shadow-map sampler", |d| unsafe { d.create_sampler(&info, None) })?;
        Ok(ShadowMap { map, sampler })
    }

    pub fn size(&self) -> u32 {
        self.map.extent.width
    }

    pub fn sampler(&self) -> vk::Sampler {
        self.sampler.raw()
    }

    /// Bind the map for ADSM lookups in `set`.
    pub fn bind(&self, set: &DescriptorSet) -> Result<()> {
        set.bind_sampled(binding::SHADOW_MAP, &self.map, self.sampler())
    }

    pub fn memory(&self) -> Vec<(&'static str, u64)> {
        vec![("shadow_map", self.map.bytes)]
    }

    /// Begin depth rendering into the map: cleared by the frame's first draw, kept after.
    pub fn begin_rendering(&self, ctx: &GpuContext, cmd: vk::CommandBuffer, clear: bool) {
        let extent = self.map.extent_2d();
        let depth = vk::RenderingAttachmentInfo::default()
            .image_view(self.map.view)
            .image_layout(vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL)
            .load_op(if clear { vk::AttachmentLoadOp::CLEAR } else { vk::AttachmentLoadOp::LOAD })
            .store_op(vk::AttachmentStoreOp::STORE)
            .clear_value(vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 1.0, stencil: 0 } });
        let rendering = vk::RenderingInfo::default()
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent })
            .layer_count(1)
            .depth_attachment(&depth);
        // SAFETY: `cmd` is recording and the map is in DEPTH_ATTACHMENT (the pass declared it).
        unsafe { ctx.device.cmd_begin_rendering(cmd, &rendering) };
        set_viewport(&ctx.device, cmd, extent);
    }
}

/// A depth-only pipeline into the shadow map (strands as lines, meshes as triangles).
pub fn shadow_desc<'a>(vertex: &'a Shader, fragment: Option<&'a Shader>, topology: vk::PrimitiveTopology) -> GraphicsDesc<'a> {
    GraphicsDesc {
        vertex,
        fragment,
        topology,
        color_formats: &[],
        depth_format: Some(SHADOW_FORMAT),
        depth_test: true,
        depth_write: true,
        blend: false,
        cull: vk::CullModeFlags::NONE,
    }
}

/// Draws one hair style into the shadow map.
pub struct ShadowMapPass {
    pipeline: Pipeline,
    descriptors: DescriptorSet,
}

impl ShadowMapPass {
    pub fn new(ctx: &GpuContext, geometry: &HairGeometry, uniforms: &Buffer, instances: &Buffer) -> Result<ShadowMapPass> {
        let vertex = Shader::load("shadow_map/shadow_map.vert")?;
        let fragment = Shader::load("shadow_map/shadow_map.frag")?;
        let descriptors = DescriptorSet::for_shaders(ctx, &[&vertex, &fragment])?;
        descriptors.bind_buffer(binding::FRAME, uniforms)?;
        geometry.bind_points(&descriptors)?;
        descriptors.bind_buffer(binding::INSTANCES, instances)?;
        descriptors.check_complete("shadow_map")?;
        let layout = PipelineLayout::new(ctx, &descriptors, 0, vk::ShaderStageFlags::empty())?;
        let pipeline = pipeline::graphics(ctx, &shadow_desc(&vertex, Some(&fragment), vk::PrimitiveTopology::LINE_LIST), &layout)?;
        Ok(ShadowMapPass { pipeline, descriptors })
    }

    pub fn bind_instances(&self, instances: &Buffer) -> Result<()> {
        self.descriptors.bind_buffer(binding::INSTANCES, instances)
    }

    #[allow(clippy::too_many_arguments)]
    pub fn add(
        &self,
        frame: &mut FrameRecorder,
        map: &ShadowMap,
        geometry: &HairGeometry,
        uniforms: &Buffer,
        instances: (&Buffer, [(u32, u32); 2]),
        indices: u32,
        line_width: f32,
        clear: bool,
    ) -> Result<()> {
        // Each copy once: a copy both rasterized and raymarched has two entries.
        let (instance_buffer, copies) = instances;
        let uses = [
            buffer(instance_buffer, Use::StorageRead(Stage::Vertex)),
            buffer(uniforms, Use::StorageRead(Stage::Vertex)),
            buffer(&geometry.positions, Use::Sampled(Stage::Vertex)),
            buffer(&geometry.colors, Use::Sampled(Stage::Vertex)),
            buffer(&geometry.indices, Use::IndexInput),
            image(&map.map, Use::DepthAttachment),
        ];
        frame.pass("shadow_map", &uses, |ctx, cmd| {
            map.begin_rendering(ctx, cmd, clear);
            self.pipeline.bind(ctx, cmd, &self.descriptors);
            let device = &ctx.device;
            // SAFETY: recording inside the map's rendering scope with this pass's pipeline bound;
            // `indices` (a prefix of whole strands) index the bound positions.
            unsafe {
                device.cmd_set_line_width(cmd, line_width);
                device.cmd_bind_index_buffer(cmd, geometry.indices.raw, 0, vk::IndexType::UINT32);
                for &(first, count) in copies.iter().filter(|c| c.1 > 0) {
                    device.cmd_draw_indexed(cmd, indices, count, 0, 0, first);
                }
                device.cmd_end_rendering(cmd);
            }
        })
    }
}
