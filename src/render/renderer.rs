//! The renderer for a scene (hair styles and meshes) into one view size: what it owns, how it
//! is built (every limit checked first, see `limits`), and the frame loop that grows the
//! linked list and renders again when a frame overflowed it. Frames are recorded in
//! `frame.rs`; resources that follow the settings are rebuilt in `rebuild.rs`.

use super::camera::Camera;
use super::composite::CompositePass;
use super::content::{scene_sphere, StyleRef};
use super::graph::{ResourceStates, Submission};
use super::limits;
use super::lod;
use super::meshes::MeshPass;
use super::ppll::{self, PpllPool};
use super::report::FrameOutput;
use super::resolve::ResolvePass;
use super::shadow_map::ShadowMap;
use super::style::{self, Shared, StyleSlot};
use super::targets::Targets;
use super::volume::{self, VolumeGrid, VolumeSamplers};
use crate::gpu::{Buffer, GpuContext, Profiler, Submitter};
use crate::settings::{RenderSettings, StrandRasterizer, WidthMode};
use glam::Vec3;
use anyhow::Result;
use ash::vk;
use gpu_allocator::MemoryLocation;
use std::sync::Arc;

pub struct Renderer {
    pub width: u32,
    pub height: u32,
    pub(super) targets: Targets,
    pub(super) shadow_map: ShadowMap,
    /// What the shadow map holds (None: nothing reusable, e.g. moving hair).
    pub(super) shadow_drawn: Option<super::shadow_map::ShadowKey>,
    /// What the occlusion depth holds (None: nothing reusable).
    pub(super) occlusion_drawn: Option<super::occlusion::OcclusionKey>,
    pub(super) pool: PpllPool,
    pub(super) resolve: ResolvePass,
    pub(super) composite: CompositePass,
    pub(super) volume_samplers: VolumeSamplers,
    pub(super) slots: Vec<StyleSlot>,
    pub(super) meshes: Option<MeshPass>,
    /// Every copy's offset, for the meshes (w unused).
    pub(super) mesh_instances: Buffer,
    /// Where the copies of the scene stand (one at the origin when `instances` is 1).
    pub(super) offsets: Vec<glam::Vec3>,
    /// One copy of the scene: every style and mesh.
    pub(super) scene_center: glam::Vec3,
    pub(super) scene_radius: f32,
    pub(super) frame_index: u64,
    pub(super) profiler: Profiler,
    /// The frames' command buffer and fence, reused every submission.
    pub(super) submitter: Submitter,
    pub(super) states: ResourceStates,
    /// Last: every resource above goes before the context's handle.
    pub(super) ctx: Arc<GpuContext>,
}

pub(super) fn mesh_instance_buffer(ctx: &GpuContext, offsets: &[glam::Vec3]) -> Result<Buffer> {
    let mut buffer = Buffer::new(ctx, "mesh instances", (offsets.len().max(1) * 16) as u64, vk::BufferUsageFlags::STORAGE_BUFFER, MemoryLocation::CpuToGpu)?;
    let data: Vec<[f32; 4]> = offsets.iter().map(|o| o.extend(0.0).to_array()).collect();
    buffer.mapped_mut()?[..data.len() * 16].copy_from_slice(bytemuck::cast_slice(&data));
    Ok(buffer)
}

/// Passes a frame may time: the fixed ones and three per screen tile.
fn timed_passes(tiles: u32) -> u32 {
    16 + 3 * tiles
}

/// Pixels a line is drawn wide: with anti-aliasing, wide enough for the coverage to fall off.
pub fn drawn_line_width(ctx: &GpuContext, settings: &RenderSettings) -> f32 {
    line_width_for(ctx, settings, settings.strand_width)
}

pub(super) fn line_width_for(ctx: &GpuContext, settings: &RenderSettings, strand_width: f32) -> f32 {
    if !ctx.wide_lines {
        return 1.0;
    }
    let width = if settings.antialiasing { strand_width.ceil() + 2.0 } else { strand_width.round().max(1.0) };
    width.clamp(ctx.line_width_range[0], ctx.line_width_range[1])
}

/// World width of a strand at the view depth of `point`: its thickness × `thickness_scale` in
/// world mode; in pixel mode, `pixel_width` pixels' world size there (as the rasterizer, the
/// volume and the reference see it).
pub fn strand_world_width(settings: &RenderSettings, camera: &Camera, height: u32, point: Vec3, pixel_width: f32, thickness: f32) -> f32 {
    match settings.width_mode {
        WidthMode::World => thickness * settings.thickness_scale,
        WidthMode::Pixels => {
            let depth = (point - camera.eye).dot((camera.target - camera.eye).normalize_or(Vec3::NEG_Z)).max(camera.near);
            pixel_width * 2.0 * (camera.fov_y * 0.5).tan() / height as f32 * depth
        }
    }
}

/// Pixels a strand `thickness` world units wide spans on screen at `depth` along the view.
pub fn projected_pixels(camera: &Camera, height: u32, thickness: f32, depth: f32) -> f32 {
    thickness * height as f32 / (2.0 * (camera.fov_y * 0.5).tan() * depth.max(camera.near))
}

/// A style's strand width on screen in pixels: the widest it gets (`widest`, the line width to
/// rasterize) or at its centre (for estimates). Pixel mode: the style's width or
/// `strand_width`; world mode: its thickest point × `thickness_scale`, projected at the
/// nearest depth of its bounding sphere (or at its centre's).
/// `thickest` is the style's largest per-point thickness, `sphere` its bounding sphere.
pub fn strand_pixels(settings: &RenderSettings, style_width: Option<f32>, thickest: f32, sphere: (Vec3, f32), camera: &Camera, height: u32, widest: bool) -> f32 {
    match settings.width_mode {
        WidthMode::Pixels => style_width.unwrap_or(settings.strand_width),
        WidthMode::World => {
            let forward = (camera.target - camera.eye).normalize_or(Vec3::NEG_Z);
            let centre_depth = (sphere.0 - camera.eye).dot(forward);
            let depth = if widest { centre_depth - sphere.1 } else { centre_depth };
            projected_pixels(camera, height, thickest * settings.thickness_scale, depth)
        }
    }
}

/// Fragments the first linked-list pool is sized for (later frames adapt it): per style and
/// copy (`offsets`, the crowd's), the projected fragments of the strands the copy draws (its
/// strand level of detail's subset; with the line pipeline the nearest rasterized copy's, as
/// the frame draws them) where it is rasterized (level < 1), and one per pixel of its
/// bounding sphere on screen where it is raymarched (level > 0).
pub(super) fn initial_nodes(styles: &[StyleRef], settings: &RenderSettings, camera: &Camera, width: u32, height: u32, offsets: &[Vec3]) -> u64 {
    if settings.ppll_nodes != 0 {
        return settings.ppll_nodes as u64;
    }
    let per_copy_lod = settings.strand_rasterizer == StrandRasterizer::Compute;
    let mut nodes = 0;
    for s in styles {
        let levels: Vec<f32> = offsets.iter().map(|&o| lod::level(settings, camera.eye, s.hair.center + o, s.hair.radius, camera.fov_y)).collect();
        let rasterized: Vec<Vec3> = offsets.iter().zip(&levels).filter(|(_, &l)| l < 1.0).map(|(&o, _)| o).collect();
        for (&o, _) in offsets.iter().zip(&levels).filter(|(_, &l)| l > 0.0) {
            nodes += sphere_pixels(camera, (s.hair.center + o, s.hair.radius), width, height);
        }
        if rasterized.is_empty() {
            continue;
        }
        let thickest = s.hair.positions.iter().map(|p| p[3]).fold(0.0f32, f32::max);
        let w = strand_pixels(settings, s.width, thickest, (s.hair.center, s.hair.radius), camera, height, false);
        let crossings = super::crossings::StrandCrossings::of(s.hair);
        let pixel_width = s.width.unwrap_or(settings.strand_width);
        let base = if thickest > 0.0 { thickest } else { 1.0 };
        let choose = |center: Vec3| super::strand_lod::choose(settings, &crossings, camera, height, center, pixel_width, base);
        let nearest_lod = lod::nearest(camera.eye, rasterized.iter().map(|&o| s.hair.center + o)).map(choose);
        // Copies past the first few are sampled: a crowd of thousands would otherwise project
        // every strand of every copy (the estimate scales the sample up).
        let stride = rasterized.len().div_ceil(ESTIMATED_COPIES);
        let (mut sampled, mut sampled_nodes) = (0u64, 0u64);
        for &o in rasterized.iter().step_by(stride) {
            let strand_lod = match (per_copy_lod, nearest_lod) {
                (false, Some(l)) => l,
                _ => choose(s.hair.center + o),
            };
            let (_, _, indices) = crate::hair::prepare::lod_prefix(&s.hair.strand_ends, &s.hair.lod.keys, settings.strand_ratio, strand_lod.target);
            let drawn = &s.hair.indices[..indices as usize];
            let view_proj = camera.view_projection() * glam::Mat4::from_translation(o);
            sampled_nodes += ppll::estimate_fragments(&s.hair.positions, drawn, view_proj, width, height, w + 1.0);
            sampled += 1;
        }
        nodes += sampled_nodes * rasterized.len() as u64 / sampled;
    }
    nodes
}

/// Rasterized copies whose fragments `initial_nodes` projects one by one, at most.
const ESTIMATED_COPIES: usize = 16;

/// Pixels a sphere covers on screen (the disc of its angular radius, at most the view).
pub fn sphere_pixels(camera: &Camera, sphere: (Vec3, f32), width: u32, height: u32) -> u64 {
    let all = width as u64 * height as u64;
    let distance = (sphere.0 - camera.eye).length();
    if distance <= sphere.1 {
        return all;
    }
    let angle = (sphere.1 / distance).asin();
    let radius_px = angle.tan() * height as f32 / (2.0 * (camera.fov_y * 0.5).tan());
    ((std::f32::consts::PI * radius_px * radius_px).ceil() as u64).min(all)
}

impl Renderer {
    /// A renderer for one style. `settings` and `camera` size the first linked-list pool;
    /// later frames adapt it.
    pub fn new(
        ctx: Arc<GpuContext>,
        hair: &crate::hair::PreparedHair,
        hints: &crate::hair::ShadingHints,
        settings: &RenderSettings,
        camera: &Camera,
        width: u32,
        height: u32,
    ) -> Result<Renderer> {
        Self::for_scene(ctx, &[StyleRef { hair, hints, width: None }], &[], settings, camera, width, height)
    }

    /// A renderer for several styles (each with its own level of detail, volume and
    /// material) and opaque meshes, all in one frame and one sorted linked list. Every
    /// resource is sized and checked against the device's limits before any is made.
    pub fn for_scene(
        ctx: Arc<GpuContext>,
        styles: &[StyleRef],
        mesh_list: &[crate::mesh::Mesh],
        settings: &RenderSettings,
        camera: &Camera,
        width: u32,
        height: u32,
    ) -> Result<Renderer> {
        let (scene_center, scene_radius) = scene_sphere(styles, mesh_list);
        let offsets = lod::instance_offsets(settings.instances, scene_radius);
        let first_pool = limits::check_scene(&ctx, styles, mesh_list, settings, camera, (width, height), &offsets)?;
        let targets = Targets::new(&ctx, width, height, !mesh_list.is_empty())?;
        let pool = PpllPool::new(&ctx, width, height, first_pool)?;
        let shadow_map = ShadowMap::new(&ctx, settings.shadow_map_size)?;
        let volume_samplers = volume::create_samplers(&ctx)?;
        let mut slots = Vec::with_capacity(styles.len());
        {
            let shared = Shared { shadow_map: &shadow_map, pool: &pool, targets: &targets, samplers: &volume_samplers, instances: offsets.len() };
            for style in styles {
                slots.push(StyleSlot::new(&ctx, style, settings, camera, height, &shared)?);
            }
        }
        let resolve = ResolvePass::new(&ctx, &targets, &slots[0].uniforms, &pool, settings.k_buffer)?;
        let composite = CompositePass::new(&ctx, &targets)?;
        let mesh_instances = mesh_instance_buffer(&ctx, &offsets)?;
        let meshes = if mesh_list.is_empty() {
            None
        } else {
            Some(MeshPass::new(&ctx, mesh_list, &slots[0].uniforms, &mesh_instances, &shadow_map)?)
        };
        let profiler = Profiler::new(&ctx, timed_passes(pool.tiles))?;
        let submitter = ctx.submitter()?;
        let mut renderer = Renderer {
            width,
            height,
            targets,
            shadow_map,
            shadow_drawn: None,
            occlusion_drawn: None,
            pool,
            resolve,
            composite,
            volume_samplers,
            slots,
            meshes,
            mesh_instances,
            offsets,
            scene_center,
            scene_radius,
            frame_index: 0,
            profiler,
            submitter,
            states: ResourceStates::default(),
            ctx,
        };
        renderer.update_crowd_sphere();
        Ok(renderer)
    }

    /// Every style's light view covers every copy of every style and mesh, so they all
    /// share one shadow map.
    pub(super) fn update_crowd_sphere(&mut self) {
        let (center, radius) = lod::crowd_sphere(self.scene_center, self.scene_radius, &self.offsets);
        for slot in &mut self.slots {
            slot.scene.center = center;
            slot.scene.radius = radius;
        }
    }

    pub fn context(&self) -> &Arc<GpuContext> {
        &self.ctx
    }

    /// Hair styles this renderer draws.
    pub fn styles(&self) -> usize {
        self.slots.len()
    }

    /// Render one frame with `camera`; read the image back if `readback`. A frame whose
    /// fragments overflow the linked-list pool grows the pool and is rendered again.
    pub fn render(&mut self, settings: &RenderSettings, camera: &Camera, submission: Submission, readback: bool) -> Result<FrameOutput> {
        self.follow_settings(settings, camera)?;
        let time = self.frame_index as f32 / 60.0;
        self.slots.iter_mut().for_each(|s| s.scene.time = time);
        self.frame_index += 1;
        loop {
            let output = self.render_once(settings, camera, submission, readback)?;
            let Some(ppll) = output.ppll else { return Ok(output) };
            let generation = self.pool.generation;
            let again = self.pool.adapt(&self.ctx, ppll.nodes, self.height)?;
            if self.pool.generation != generation {
                for slot in &self.slots {
                    slot.strands.bind_pool(&self.pool)?;
                    slot.raymarch.bind_pool(&self.pool)?;
                }
                self.resolve.bind_pool(&self.pool)?;
            }
            if self.profiler.max_passes() < timed_passes(self.pool.tiles) {
                // More tiles time more passes (three per tile).
                self.ctx.wait_idle()?;
                self.profiler = Profiler::new(&self.ctx, timed_passes(self.pool.tiles))?;
            }
            if !again {
                return Ok(output);
            }
            log::info!("ppll: {} nodes overflowed the pool; grew to {} and rendering again", ppll.nodes, self.pool.capacity);
        }
    }

    /// Show `pixels` (RGBA8 sRGB, the view's size, top row first) as the output image, for
    /// images made on the host (the viewer's reference renderer).
    pub fn show_pixels(&mut self, pixels: &[u8]) -> Result<()> {
        let bytes = self.width as usize * self.height as usize * 4;
        anyhow::ensure!(pixels.len() == bytes, "an image of {} bytes for a {}x{} view", pixels.len(), self.width, self.height);
        self.targets.readback.mapped_mut()?[..bytes].copy_from_slice(pixels);
        let mut frame = super::graph::FrameRecorder::new(&self.ctx, &mut self.submitter, &mut self.profiler, &mut self.states, Submission::Single);
        super::upload::add(&mut frame, &self.targets)?;
        frame.finish()?;
        Ok(())
    }

    /// Keep a host-visible copy of the first style's voxel counts after every voxelization
    /// (tests, tools).
    pub fn read_voxel_counts(&mut self, enable: bool) -> Result<()> {
        let ctx = self.ctx.clone();
        self.slots[0].volume.keep_counts(&ctx, enable)
    }

    /// The first style's counts of the last voxelization (x fastest), if `read_voxel_counts` is on.
    pub fn voxel_counts(&self) -> Result<Option<Vec<u32>>> {
        self.slots[0].volume.counts()
    }

    /// The first style's occupancy (one word per occupancy cell) of the last build, if
    /// `read_voxel_counts` is on.
    pub fn voxel_occupancy(&self) -> Result<Option<Vec<u32>>> {
        self.slots[0].volume.occupancy()
    }

    /// The first style's normalised tangent moments (xx, yy, zz, xy, xz, yz per
    /// half-resolution cell) of the last build, if `read_voxel_counts` is on.
    pub fn voxel_moments(&self) -> Result<Option<Vec<[f32; 6]>>> {
        self.slots[0].volume.moments()
    }

    /// The first style's volume grid.
    pub fn volume_grid(&self) -> VolumeGrid {
        self.slots[0].volume.grid
    }

    /// Record into `cmd` (a command buffer the caller submits, after the last `render`) the
    /// barrier that makes the output image a transfer source, and return the image and its
    /// size. The renderer's tracked state follows, so the next frame orders its writes after
    /// the caller's read (the viewer's blit into the swapchain).
    pub fn output_for_transfer(&mut self, cmd: vk::CommandBuffer) -> (vk::Image, vk::Extent2D) {
        use super::graph;
        graph::record_barriers(&self.ctx, &mut self.states, cmd, &[graph::image(&self.targets.output, graph::Use::TransferSrc)]);
        (self.targets.output.raw, self.targets.extent())
    }

    /// GPU memory by resource, in bytes (summed over the styles).
    pub fn memory(&self) -> Vec<(&'static str, u64)> {
        let mut out: Vec<(&'static str, u64)> = Vec::new();
        let mut add = |items: Vec<(&'static str, u64)>| {
            for (name, bytes) in items {
                match out.iter_mut().find(|(n, _)| *n == name) {
                    Some(entry) => entry.1 += bytes,
                    None => out.push((name, bytes)),
                }
            }
        };
        for slot in &self.slots {
            add(slot.geometry.memory());
        }
        add(self.targets.memory());
        add(self.pool.memory());
        add(self.shadow_map.memory());
        for slot in &self.slots {
            add(slot.memory());
        }
        if let Some(m) = &self.meshes {
            add(m.memory());
        }
        out
    }

    pub fn ppll_capacity(&self) -> u64 {
        self.pool.capacity
    }

    /// Resources the barrier tracker holds state for (tests: it forgets dropped ones).
    pub fn tracked_resources(&self) -> usize {
        self.states.len()
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        // Every field's resources may still be in use on the GPU; they drop after this.
        let _ = self.ctx.wait_idle();
    }
}

/// The volume grid a style would get for this view (the limit checks use it too).
pub(super) fn style_grid(style: &StyleRef, settings: &RenderSettings, camera: &Camera, height: u32) -> VolumeGrid {
    style::grid_for(settings, camera, style::volume_bounds(style, settings), style.hair.radius, height)
}
