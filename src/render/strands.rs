//! Strand rasterization: hair as a line list, Kajiya-Kay shaded, ADSM shadowed, with
//! line-coverage anti-aliasing. Three variants:
//! - transparent (default): every fragment is appended to the per-pixel linked list; depth
//!   is tested (against opaque geometry) but not written. With anti-aliasing and
//!   `strand_rasterizer = compute` (the default) a compute pass walks each segment's pixels
//!   (shaders/strands/rasterize.comp) instead of the line pipeline, to the same image;
//! - opaque (`transparency = off`): depth-tested and written, coverage blended unsorted.
//!
//! Reads: frame uniforms, instances, hair positions / tangents / colours / indices, shadow
//! map, density and transmittance volumes, depth, occlusion depth and the vertex light cache
//! (the compute rasterizer). Writes: the PPLL (heads, counter, nodes), or the colour target
//! and depth when opaque.

use super::draw::set_viewport_scissor;
use super::geometry::HairGeometry;
use super::graph::{buffer, image, FrameRecorder, Stage, Use};
use super::ppll::PpllPool;
use super::shadow_map::ShadowMap;
use super::targets::{Targets, COLOR_FORMAT, DEPTH_FORMAT};
use super::vertex_light::LightCache;
use super::volume::{VolumeResources, VolumeSamplers};
use crate::gpu::pipeline::{self, GraphicsDesc, LINEAR_ROW_GROUPS};
use crate::gpu::{Buffer, DescriptorSet, GpuContext, Pipeline, PipelineLayout, Shader};
use crate::shader_interface::binding;
use anyhow::Result;
use ash::vk;

/// Most invocations the compute rasterizer runs on a CPU driver, each then walking every
/// this-many-th strand. Lavapipe pays about 0.4 µs per invocation of this shader before it does
/// anything (an invocation that returned at once: 57 ms for the bear's 150,000 strands at 8
/// radii), so the bear's short strands (3 segments) paid more for their invocations than for
/// their pixels. Its frame at 8 radii, uncapped against 4,096 (one process, 3 rounds): 304
/// against 228 ms; the default view's 9,000 strands are unchanged. A GPU keeps one strand per
/// invocation: it needs the threads to hide latency.
pub const CPU_STRAND_INVOCATIONS: u32 = 4096;

/// The compute rasterizer's invocation cap on `ctx`'s device.
pub fn strand_invocations(ctx: &GpuContext) -> u32 {
    if ctx.properties.device_type == vk::PhysicalDeviceType::CPU {
        CPU_STRAND_INVOCATIONS
    } else {
        u32::MAX
    }
}

pub struct StrandPass {
    opaque: Pipeline,
    transparent: Pipeline,
    /// The compute rasterizer for transparent anti-aliased strands.
    compute: Pipeline,
    descriptors: DescriptorSet,
}

/// rasterize.comp's push constants (the tile first: an ivec4 aligns to 16 bytes).
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct RasterizePush {
    /// Pixels [x0, y0) to [x1, y1).
    tile: [i32; 4],
    strands: u32,
    /// Entry of the first rasterized copy's own level in the instance buffer.
    copy_lods_at: u32,
    /// 1: test against the meshes' depth; 0: no meshes (the fetch costs a third of the pass).
    depth_test: u32,
    /// 1: cull against the occlusion depth this frame drew (render/occlusion.rs).
    occlusion: u32,
    /// 1: sub-pixel strands may leave one fragment per column (`column_lod`: see rasterize.comp).
    one_per_column: u32,
    /// Entry of the first rasterized copy's vertex light cache mode (vertex_light.rs).
    copy_lights_at: u32,
    /// Words per slot of the vertex light cache.
    light_slot_points: u32,
}

/// What one strand draw reads, besides the pass's own bindings.
pub struct StrandDraw<'a> {
    pub geometry: &'a HairGeometry,
    pub uniforms: &'a Buffer,
    /// The instance buffer and how many of its first entries are rasterized.
    pub instances: (&'a Buffer, u32),
    pub shadow: &'a ShadowMap,
    pub volume: &'a VolumeResources,
    pub transparent: bool,
    /// Transparent strands through the compute rasterizer instead of the line pipeline.
    pub compute: bool,
    /// Where the rasterized copies' own strand levels start in the instance buffer (entries).
    pub copy_lods_at: u32,
    /// Where their vertex light cache modes start (entries).
    pub copy_lights_at: u32,
    /// The frame draws meshes: the compute rasterizer tests against their depth.
    pub depth_test: bool,
    /// The frame drew the occlusion depth: the compute rasterizer culls against it.
    pub occlusion: bool,
    /// `strand_lod` and `column_lod`: the compute rasterizer may draw a sub-pixel strand as one
    /// fragment per column (shaders/strands/rasterize.comp); else every strand keeps its
    /// anti-aliased footprint.
    pub one_per_column: bool,
    /// The style's vertex light cache and what each of the compute rasterizer's copies does
    /// with it (vertex_light.rs; the modes are in the instance buffer).
    pub vertex_light: (&'a super::vertex_light::VertexLightCache, &'a [LightCache]),
    pub line_width: f32,
    /// Indices drawn (the strands `strand_ratio` keeps).
    pub indices: u32,
    /// Strands drawn: the prefix those indices belong to.
    pub strands: u32,
    /// The screen tile drawn (the whole view unless the linked list is rendered in tiles).
    pub tile: vk::Rect2D,
}

impl StrandPass {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        ctx: &GpuContext,
        geometry: &HairGeometry,
        uniforms: &Buffer,
        instances: &Buffer,
        shadow: &ShadowMap,
        pool: &PpllPool,
        volume: &VolumeResources,
        samplers: &VolumeSamplers,
        targets: &Targets,
        vertex_light: &super::vertex_light::VertexLightCache,
    ) -> Result<StrandPass> {
        let vertex = Shader::load("strands/strands.vert")?;
        let opaque_fragment = Shader::load("strands/strands.frag")?;
        let list_fragment = Shader::load("strands/ppll_insert.frag")?;
        let rasterize = Shader::load("strands/rasterize.comp")?;
        let descriptors = DescriptorSet::for_shaders(ctx, &[&vertex, &opaque_fragment, &list_fragment, &rasterize])?;
        descriptors.bind_buffer(binding::FRAME, uniforms)?;
        geometry.bind_points(&descriptors)?;
        descriptors.bind_buffer(binding::INSTANCES, instances)?;
        descriptors.bind_buffer(binding::STRAND_WALK, &geometry.strand_walk)?;
        descriptors.bind_sampled(binding::SCENE_DEPTH, &targets.depth, ctx.nearest_sampler())?;
        descriptors.bind_storage_image(binding::OCCLUSION_DEPTH, &targets.occlusion_depth)?;
        descriptors.bind_buffer(binding::VERTEX_LIGHT, &vertex_light.buffer)?;
        shadow.bind(&descriptors)?;
        pool.bind(&descriptors)?;
        volume.bind_sampled(&descriptors, samplers)?;
        descriptors.check_complete("strands")?;
        let layout = PipelineLayout::new(ctx, &descriptors, 0, vk::ShaderStageFlags::empty())?;
        let mut desc = GraphicsDesc {
            vertex: &vertex,
            fragment: Some(&opaque_fragment),
            topology: vk::PrimitiveTopology::LINE_LIST,
            color_formats: &[COLOR_FORMAT],
            depth_format: Some(DEPTH_FORMAT),
            depth_test: true,
            depth_write: true,
            blend: true,
            cull: vk::CullModeFlags::NONE,
        };
        let opaque = pipeline::graphics(ctx, &desc, &layout)?;
        desc.fragment = Some(&list_fragment);
        desc.color_formats = &[];
        desc.depth_write = false;
        desc.blend = false;
        let transparent = pipeline::graphics(ctx, &desc, &layout)?;
        let push_bytes = std::mem::size_of::<RasterizePush>() as u32;
        let compute_layout = PipelineLayout::new(ctx, &descriptors, push_bytes, vk::ShaderStageFlags::COMPUTE)?;
        let compute = pipeline::compute(ctx, &rasterize, &compute_layout)?;
        Ok(StrandPass { opaque, transparent, compute, descriptors })
    }

    pub fn bind_shadow_map(&self, shadow: &ShadowMap) -> Result<()> {
        shadow.bind(&self.descriptors)
    }

    pub fn bind_instances(&self, instances: &Buffer) -> Result<()> {
        self.descriptors.bind_buffer(binding::INSTANCES, instances)
    }

    pub fn bind_volume(&self, volume: &VolumeResources, samplers: &VolumeSamplers) -> Result<()> {
        volume.bind_sampled(&self.descriptors, samplers)
    }

    pub fn bind_pool(&self, pool: &PpllPool) -> Result<()> {
        pool.bind(&self.descriptors)
    }

    pub fn add(&self, frame: &mut FrameRecorder, targets: &Targets, pool: &PpllPool, draw: &StrandDraw) -> Result<()> {
        if draw.compute && draw.transparent {
            return self.add_compute(frame, targets, pool, draw);
        }
        let (instance_buffer, instance_count) = draw.instances;
        let geometry = draw.geometry;
        let transparent = draw.transparent;
        let mut uses = vec![
            buffer(instance_buffer, Use::StorageRead(Stage::Vertex)),
            buffer(draw.uniforms, Use::StorageRead(Stage::Vertex)),
            buffer(draw.uniforms, Use::StorageRead(Stage::Fragment)),
            buffer(&geometry.positions, Use::Sampled(Stage::Vertex)),
            buffer(&geometry.tangents, Use::Sampled(Stage::Vertex)),
            buffer(&geometry.colors, Use::Sampled(Stage::Vertex)),
            buffer(&geometry.indices, Use::IndexInput),
            image(&draw.shadow.map, Use::Sampled(Stage::Vertex)),
        ];
        uses.extend(draw.volume.sampled_uses(Stage::Vertex));
        if transparent {
            uses.push(image(&targets.depth, Use::DepthTest));
            uses.extend(pool.uses(Use::StorageWrite(Stage::Fragment)));
        } else {
            uses.push(image(&targets.color, Use::ColorAttachment));
            uses.push(image(&targets.depth, Use::DepthAttachment));
        }
        frame.pass("strands", &uses, |ctx, cmd| {
            let extent = targets.extent();
            let color = [vk::RenderingAttachmentInfo::default()
                .image_view(targets.color.view)
                .image_layout(vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
                .load_op(vk::AttachmentLoadOp::LOAD)
                .store_op(vk::AttachmentStoreOp::STORE)];
            let depth = vk::RenderingAttachmentInfo::default()
                .image_view(targets.depth.view)
                .image_layout(if transparent {
                    vk::ImageLayout::DEPTH_READ_ONLY_OPTIMAL
                } else {
                    vk::ImageLayout::DEPTH_ATTACHMENT_OPTIMAL
                })
                .load_op(vk::AttachmentLoadOp::LOAD)
                .store_op(if transparent { vk::AttachmentStoreOp::NONE } else { vk::AttachmentStoreOp::STORE });
            let mut rendering = vk::RenderingInfo::default()
                .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent })
                .layer_count(1)
                .depth_attachment(&depth);
            if !transparent {
                rendering = rendering.color_attachments(&color);
            }
            let device = &ctx.device;
            // SAFETY: `cmd` is recording; the attachments are in the layouts the pass declared.
            unsafe { device.cmd_begin_rendering(cmd, &rendering) };
            set_viewport_scissor(device, cmd, extent, draw.tile);
            let pipeline = if transparent { &self.transparent } else { &self.opaque };
            pipeline.bind(ctx, cmd, &self.descriptors);
            // SAFETY: inside the rendering scope with the pipeline bound; the index buffer holds
            // `draw.indices` (a prefix of whole strands) into the bound vertex buffers.
            unsafe {
                device.cmd_set_line_width(cmd, draw.line_width);
                device.cmd_bind_index_buffer(cmd, geometry.indices.raw, 0, vk::IndexType::UINT32);
                device.cmd_draw_indexed(cmd, draw.indices, instance_count, 0, 0, 0);
                device.cmd_end_rendering(cmd);
            }
        })
    }

    /// The compute rasterizer: one invocation per strand and rasterized copy, the tile's
    /// pixels only.
    fn add_compute(&self, frame: &mut FrameRecorder, targets: &Targets, pool: &PpllPool, draw: &StrandDraw) -> Result<()> {
        let (instance_buffer, instance_count) = draw.instances;
        let geometry = draw.geometry;
        let stage = Stage::Compute;
        let mut uses = vec![
            buffer(instance_buffer, Use::StorageRead(stage)),
            buffer(draw.uniforms, Use::StorageRead(stage)),
            buffer(&geometry.positions, Use::Sampled(stage)),
            buffer(&geometry.tangents, Use::Sampled(stage)),
            buffer(&geometry.colors, Use::Sampled(stage)),
            buffer(&geometry.indices, Use::Sampled(stage)),
            buffer(&geometry.strand_walk, Use::Sampled(stage)),
            image(&draw.shadow.map, Use::Sampled(stage)),
            image(&targets.depth, Use::Sampled(stage)),
            image(&targets.occlusion_depth, Use::StorageRead(stage)),
        ];
        uses.extend(draw.volume.sampled_uses(stage));
        uses.extend(pool.uses(Use::StorageWrite(stage)));
        let (cache, modes) = draw.vertex_light;
        if modes.contains(&LightCache::Store) {
            uses.push(buffer(&cache.buffer, Use::StorageWrite(stage)));
        } else if modes.contains(&LightCache::Read) {
            uses.push(buffer(&cache.buffer, Use::StorageRead(stage)));
        }
        let strands = draw.strands;
        let tile = draw.tile;
        let push = RasterizePush {
            tile: [
                tile.offset.x,
                tile.offset.y,
                tile.offset.x + tile.extent.width as i32,
                tile.offset.y + tile.extent.height as i32,
            ],
            strands,
            copy_lods_at: draw.copy_lods_at,
            depth_test: draw.depth_test as u32,
            occlusion: draw.occlusion as u32,
            one_per_column: draw.one_per_column as u32,
            copy_lights_at: draw.copy_lights_at,
            light_slot_points: cache.slot_points(),
        };
        frame.pass("strands", &uses, |ctx, cmd| {
            if strands == 0 || instance_count == 0 {
                return;
            }
            self.compute.bind(ctx, cmd, &self.descriptors);
            self.compute.push(ctx, cmd, bytemuck::bytes_of(&push));
            // Strands beyond one row of workgroups loop in the shader (a grid stride), and
            // on a CPU driver beyond CPU_STRAND_INVOCATIONS.
            let threads = strands.min(LINEAR_ROW_GROUPS * self.compute.local_size[0]).min(strand_invocations(ctx));
            self.compute.dispatch(ctx, cmd, [threads, instance_count, 1]);
        })
    }
}
