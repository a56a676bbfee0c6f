//! Techniques and frame assembly. Each pass lives in its own file and states what it reads
//! and writes; `Renderer::render` puts a frame together from them.

pub mod animate;
pub mod camera;
pub mod clear;
pub mod composite;
pub mod geometry;
pub mod graph;
pub mod lod;
pub mod meshes;
pub mod ppll;
pub mod raymarch;
pub mod readback;
pub mod shadow_map;
pub mod strands;
pub mod targets;
pub mod uniforms;
pub mod volume;

use crate::gpu::{Buffer, GpuContext, Profiler};
use crate::hair::{PreparedHair, ShadingHints};
use crate::settings::{RenderSettings, RendererKind, ShadowMode};
use anyhow::{bail, Result};
use ash::vk::{self, Handle};
use camera::Camera;
use geometry::HairGeometry;
use gpu_allocator::MemoryLocation;
use graph::{FrameRecorder, ResourceStates};
use ppll::{PpllPool, ResolvePass};
use serde::Serialize;
use shadow_map::{ShadowMap, ShadowMapPass};
use std::sync::Arc;
use targets::Targets;
use uniforms::{FrameUniforms, SceneInfo};
use volume::{TransmittancePass, VolumeGrid, VolumeResources, VoxelizePass};

pub use graph::Submission;

/// Linked-list figures of a delivered frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct PpllStats {
    /// Fragments the frame appended.
    pub fragments: u64,
    /// Nodes the pool holds.
    pub capacity: u64,
    /// Fragments that did not fit (always 0 in a delivered frame: it is rendered again).
    pub dropped: u64,
    /// Times the pool grew (since the renderer was made).
    pub grows: u32,
    pub shrinks: u32,
}

/// Volume figures of a frame that used the volume.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct VolumeStats {
    /// Voxels per axis.
    pub resolution: [u32; 3],
    pub voxel_size: f32,
    pub bytes: u64,
    /// Rays the raymarcher cast and their mean samples (0 when it did not run).
    pub rays: u64,
    pub samples_per_ray: f64,
    /// Samples per ray of a plain march (one per voxel along the box diagonal), for comparison.
    pub plain_samples_per_ray: u32,
}

/// Level-of-detail figures of a frame: which paths ran for how many instances.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct LodStats {
    /// Each instance's level (0 strands .. 1 volume), style after style.
    pub levels: Vec<f32>,
    /// The same levels per style (a style's copies in instance order).
    pub style_levels: Vec<Vec<f32>>,
    pub raster_instances: u32,
    pub volume_instances: u32,
}

/// What one rendered frame produced.
#[derive(Clone, Debug)]
pub struct FrameOutput {
    /// (pass, GPU milliseconds) in execution order.
    pub passes: Vec<(&'static str, f64)>,
    /// GPU time of the frame: the sum of its passes.
    pub frame_ms: f64,
    /// Pixels that hair covers.
    pub hair_pixels: u64,
    /// Linked-list figures (None when transparency is off).
    pub ppll: Option<PpllStats>,
    /// Volume figures (None when no pass used the volume).
    pub volume: Option<VolumeStats>,
    pub lod: LodStats,
    /// RGBA8, sRGB, row-major, top row first (when read back).
    pub pixels: Option<Vec<u8>>,
}

/// One hair style as the renderer takes it: its prepared strands, the shading terms its file
/// carries (a scene's material exponent among them) and its own strand width, if any.
#[derive(Clone, Copy)]
pub struct StyleRef<'a> {
    pub hair: &'a PreparedHair,
    pub hints: &'a ShadingHints,
    /// Pixels; None: `strand_width`.
    pub width: Option<f32>,
}

/// Everything a scene draws, owned (the viewer keeps it to rebuild renderers).
#[derive(Clone, Debug, Default)]
pub struct SceneContent {
    pub styles: Vec<PreparedStyle>,
    pub meshes: Vec<crate::mesh::Mesh>,
}

#[derive(Clone, Debug)]
pub struct PreparedStyle {
    pub hair: PreparedHair,
    pub hints: ShadingHints,
    pub width: Option<f32>,
}

impl SceneContent {
    pub fn single(hair: PreparedHair, hints: ShadingHints) -> SceneContent {
        SceneContent { styles: vec![PreparedStyle { hair, hints, width: None }], meshes: Vec::new() }
    }

    pub fn refs(&self) -> Vec<StyleRef<'_>> {
        self.styles.iter().map(|s| StyleRef { hair: &s.hair, hints: &s.hints, width: s.width }).collect()
    }

    pub fn strands(&self) -> usize {
        self.styles.iter().map(|s| s.hair.strands).sum()
    }

    pub fn segments(&self) -> usize {
        self.styles.iter().map(|s| s.hair.segments).sum()
    }

    /// The sphere a camera should frame (every style, mesh and copy).
    pub fn framing_sphere(&self, settings: &RenderSettings) -> (glam::Vec3, f32) {
        scene_framing(&self.refs(), &self.meshes, settings)
    }
}

/// The bounding sphere of one copy of the scene: every style and mesh (centre, radius).
fn scene_sphere(styles: &[StyleRef], meshes: &[crate::mesh::Mesh]) -> (glam::Vec3, f32) {
    let mut lo = glam::Vec3::splat(f32::MAX);
    let mut hi = glam::Vec3::splat(f32::MIN);
    for s in styles {
        lo = lo.min(s.hair.center - glam::Vec3::splat(s.hair.radius));
        hi = hi.max(s.hair.center + glam::Vec3::splat(s.hair.radius));
    }
    for m in meshes {
        let (a, b) = m.bounds();
        lo = lo.min(a);
        hi = hi.max(b);
    }
    let center = (lo + hi) * 0.5;
    let mut radius = styles.iter().map(|s| (s.hair.center - center).length() + s.hair.radius).fold(1e-6f32, f32::max);
    for m in meshes {
        radius = m.positions.iter().map(|p| (*p - center).length()).fold(radius, f32::max);
    }
    (center, radius)
}

fn scene_framing(styles: &[StyleRef], meshes: &[crate::mesh::Mesh], settings: &RenderSettings) -> (glam::Vec3, f32) {
    let (center, radius) = scene_sphere(styles, meshes);
    lod::crowd_sphere(center, radius, &lod::instance_offsets(settings.instances, radius))
}

/// What the renderer keeps per hair style: its buffers, volume, uniforms and the passes'
/// bindings to them. Every style picks its own level of detail.
struct StyleSlot {
    geometry: HairGeometry,
    /// The frame uniforms as this style sees them (its volume, width, colour, exponent).
    uniforms: Buffer,
    /// This frame's instance lists for this style, host-written each frame.
    instances: Buffer,
    shadow: ShadowMapPass,
    strands: strands::StrandPass,
    volume: VolumeResources,
    voxelize: VoxelizePass,
    transmittance: TransmittancePass,
    raymarch: raymarch::RaymarchPass,
    animate: Option<animate::AnimatePass>,
    /// The volume's bounds: the hair's, grown by the animation's reach.
    volume_bounds: (glam::Vec3, glam::Vec3),
    hair_center: glam::Vec3,
    hair_radius: f32,
    hints: ShadingHints,
    width: Option<f32>,
    scene: SceneInfo,
}

impl StyleSlot {
    fn destroy(&mut self, ctx: &GpuContext) {
        self.strands.destroy(ctx);
        self.shadow.destroy(ctx);
        self.voxelize.destroy(ctx);
        self.transmittance.destroy(ctx);
        self.raymarch.destroy(ctx);
        if let Some(a) = &mut self.animate {
            a.destroy(ctx);
        }
        self.volume.destroy(ctx);
        self.uniforms.destroy(ctx);
        self.instances.destroy(ctx);
        self.geometry.destroy(ctx);
    }
}

/// A host-visible buffer for a copy of `grid`'s voxel counts.
fn counts_readback(ctx: &GpuContext, grid: &VolumeGrid) -> Result<Buffer> {
    Buffer::new(ctx, "voxel counts readback", grid.voxels() * 4, vk::BufferUsageFlags::TRANSFER_DST, MemoryLocation::GpuToCpu)
}

/// The renderer for a scene (hair styles and meshes) into one view size.
pub struct Renderer {
    ctx: Arc<GpuContext>,
    pub width: u32,
    pub height: u32,
    targets: Targets,
    shadow_map: ShadowMap,
    pool: PpllPool,
    resolve: ResolvePass,
    composite: composite::CompositePass,
    volume_sampler: vk::Sampler,
    slots: Vec<StyleSlot>,
    meshes: Option<meshes::MeshPass>,
    /// Every copy's offset, for the meshes (w unused).
    mesh_instances: Buffer,
    /// Where the copies of the scene stand (one at the origin when `instances` is 1).
    offsets: Vec<glam::Vec3>,
    /// One copy of the scene: every style and mesh.
    scene_center: glam::Vec3,
    scene_radius: f32,
    frame_index: u64,
    profiler: Profiler,
    states: ResourceStates,
}

/// Whether a frame with these settings may read the volume.
pub fn needs_volume(settings: &RenderSettings) -> bool {
    settings.renderer != RendererKind::Raster || settings.shadows == ShadowMode::Volume || settings.ambient_occlusion
}

/// The sphere a camera should frame for `hair` drawn with these settings (its copies too).
pub fn framing_sphere(hair: &PreparedHair, settings: &RenderSettings) -> (glam::Vec3, f32) {
    let hints = ShadingHints::default();
    scene_framing(&[StyleRef { hair, hints: &hints, width: None }], &[], settings)
}

fn instance_buffer(ctx: &GpuContext, count: usize) -> Result<Buffer> {
    Buffer::new(ctx, "instances", (2 * count.max(1) * 16) as u64, vk::BufferUsageFlags::STORAGE_BUFFER, MemoryLocation::CpuToGpu)
}

fn mesh_instance_buffer(ctx: &GpuContext, offsets: &[glam::Vec3]) -> Result<Buffer> {
    let mut buffer = Buffer::new(ctx, "mesh instances", (offsets.len().max(1) * 16) as u64, vk::BufferUsageFlags::STORAGE_BUFFER, MemoryLocation::CpuToGpu)?;
    let data: Vec<[f32; 4]> = offsets.iter().map(|o| o.extend(0.0).to_array()).collect();
    buffer.mapped_mut()?[..data.len() * 16].copy_from_slice(bytemuck::cast_slice(&data));
    Ok(buffer)
}

/// The linear mean of the style's (sRGB, packed) vertex colours.
fn mean_color(colors: &[u32]) -> glam::Vec3 {
    if colors.is_empty() {
        return glam::Vec3::splat(0.5);
    }
    // A sample is enough for a mean colour, and keeps this cheap on millions of vertices.
    let stride = (colors.len() / 4096).max(1);
    let (mut sum, mut n) = (glam::Vec3::ZERO, 0.0);
    for &c in colors.iter().step_by(stride) {
        let srgb = glam::Vec3::new((c & 0xff) as f32, ((c >> 8) & 0xff) as f32, ((c >> 16) & 0xff) as f32) / 255.0;
        sum += srgb.map(uniforms::srgb_to_linear);
        n += 1.0;
    }
    sum / n
}

/// Pixels a line is drawn wide: with anti-aliasing, wide enough for the coverage to fall off.
pub fn drawn_line_width(ctx: &GpuContext, settings: &RenderSettings) -> f32 {
    line_width_for(ctx, settings, settings.strand_width)
}

fn line_width_for(ctx: &GpuContext, settings: &RenderSettings, strand_width: f32) -> f32 {
    if !ctx.wide_lines {
        return 1.0;
    }
    let width = if settings.antialiasing {
        strand_width.ceil() + 2.0
    } else {
        strand_width.round().max(1.0)
    };
    width.clamp(ctx.line_width_range[0], ctx.line_width_range[1])
}

impl Renderer {
    /// A renderer for one style. `settings` and `camera` size the first linked-list pool;
    /// later frames adapt it.
    pub fn new(
        ctx: Arc<GpuContext>,
        hair: &PreparedHair,
        hints: &ShadingHints,
        settings: &RenderSettings,
        camera: &Camera,
        width: u32,
        height: u32,
    ) -> Result<Renderer> {
        Self::for_scene(ctx, &[StyleRef { hair, hints, width: None }], &[], settings, camera, width, height)
    }

    /// A renderer for several styles (each with its own level of detail, volume and
    /// material) and opaque meshes, all in one frame and one sorted linked list.
    pub fn for_scene(
        ctx: Arc<GpuContext>,
        styles: &[StyleRef],
        mesh_list: &[crate::mesh::Mesh],
        settings: &RenderSettings,
        camera: &Camera,
        width: u32,
        height: u32,
    ) -> Result<Renderer> {
        let max = ctx.properties.limits.max_image_dimension2_d;
        if width == 0 || height == 0 || width > max || height > max {
            bail!("a {width}x{height} view is outside what {} supports (1..={max})", ctx.device_name);
        }
        if styles.is_empty() {
            bail!("a scene needs at least one hair style");
        }
        let targets = Targets::new(&ctx, width, height, !mesh_list.is_empty())?;
        let initial_nodes = match settings.ppll_nodes {
            // The raymarcher leaves at most one fragment per pixel and style.
            0 if settings.renderer == RendererKind::Raymarch => width as u64 * height as u64 * styles.len() as u64,
            0 => styles
                .iter()
                .map(|s| {
                    let w = s.width.unwrap_or(settings.strand_width);
                    ppll::estimate_fragments(&s.hair.positions, &s.hair.indices, camera.view_projection(), width, height, w + 1.0)
                })
                .sum(),
            n => n as u64,
        };
        let pool = PpllPool::new(&ctx, width, height, initial_nodes)?;
        let (scene_center, scene_radius) = scene_sphere(styles, mesh_list);
        let offsets = lod::instance_offsets(settings.instances, scene_radius);
        let shadow_map = ShadowMap::new(&ctx, settings.shadow_map_size)?;
        let volume_sampler = volume::create_sampler(&ctx)?;
        let mut slots = Vec::with_capacity(styles.len());
        for style in styles {
            slots.push(Self::new_slot(&ctx, style, settings, camera, height, &offsets, &shadow_map, &pool, &targets, volume_sampler)?);
        }
        let resolve = ResolvePass::new(&ctx, &targets, &slots[0].uniforms, &pool)?;
        let composite = composite::CompositePass::new(&ctx, &targets)?;
        let mesh_instances = mesh_instance_buffer(&ctx, &offsets)?;
        let meshes = if mesh_list.is_empty() {
            None
        } else {
            Some(meshes::MeshPass::new(&ctx, mesh_list, &slots[0].uniforms, &mesh_instances, &shadow_map)?)
        };
        let profiler = Profiler::new(&ctx, 24)?;
        let mut renderer = Renderer {
            ctx,
            width,
            height,
            targets,
            shadow_map,
            pool,
            resolve,
            composite,
            volume_sampler,
            slots,
            meshes,
            mesh_instances,
            offsets,
            scene_center,
            scene_radius,
            frame_index: 0,
            profiler,
            states: ResourceStates::default(),
        };
        renderer.update_crowd_sphere();
        Ok(renderer)
    }

    #[allow(clippy::too_many_arguments)]
    fn new_slot(
        ctx: &GpuContext,
        style: &StyleRef,
        settings: &RenderSettings,
        camera: &Camera,
        height: u32,
        offsets: &[glam::Vec3],
        shadow_map: &ShadowMap,
        pool: &PpllPool,
        targets: &Targets,
        sampler: vk::Sampler,
    ) -> Result<StyleSlot> {
        let hair = style.hair;
        let geometry = HairGeometry::new(ctx, hair)?;
        let uniforms = Buffer::new(
            ctx,
            "frame uniforms",
            std::mem::size_of::<FrameUniforms>() as u64,
            vk::BufferUsageFlags::STORAGE_BUFFER,
            MemoryLocation::CpuToGpu,
        )?;
        let instances = instance_buffer(ctx, offsets.len())?;
        let shadow = ShadowMapPass::new(ctx, &geometry, &uniforms, &instances)?;
        let reach = if settings.animate { settings.animation_amplitude * hair.radius } else { 0.0 };
        let volume_bounds = (hair.bounds_min - glam::Vec3::splat(reach), hair.bounds_max + glam::Vec3::splat(reach));
        let grid = Self::grid_for(settings, camera, volume_bounds, hair.radius, height);
        let volume = VolumeResources::new(ctx, grid)?;
        let strands = strands::StrandPass::new(ctx, &geometry, &uniforms, &instances, shadow_map, pool, &volume, sampler)?;
        let voxelize = VoxelizePass::new(ctx, &geometry, &uniforms, &volume)?;
        let transmittance = TransmittancePass::new(ctx, &uniforms, &volume, sampler)?;
        let raymarch = raymarch::RaymarchPass::new(ctx, &uniforms, targets, &instances, pool, &volume, sampler)?;
        let animate = if settings.animate {
            Some(animate::AnimatePass::new(ctx, hair, &geometry, &uniforms)?)
        } else {
            None
        };
        let base_thickness = hair.positions.iter().map(|p| p[3]).fold(0.0f32, f32::max);
        let scene = SceneInfo {
            // The light's view: set to the whole crowd by `update_crowd_sphere`.
            center: hair.center,
            radius: hair.radius,
            hair_radius: hair.radius,
            base_thickness: if base_thickness > 0.0 { base_thickness } else { 1.0 },
            pool_capacity: 0,
            pool_chunk_nodes: 0,
            volume: volume.grid,
            volume_color: mean_color(&hair.colors),
            time: 0.0,
        };
        Ok(StyleSlot {
            geometry,
            uniforms,
            instances,
            shadow,
            strands,
            volume,
            voxelize,
            transmittance,
            raymarch,
            animate,
            volume_bounds,
            hair_center: hair.center,
            hair_radius: hair.radius,
            hints: style.hints.clone(),
            width: style.width,
            scene,
        })
    }

    /// Every style's light view covers every copy of every style and mesh, so they all
    /// share one shadow map.
    fn update_crowd_sphere(&mut self) {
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
    pub fn render(
        &mut self,
        settings: &RenderSettings,
        camera: &Camera,
        submission: Submission,
        readback: bool,
    ) -> Result<FrameOutput> {
        if settings.instances as usize != self.offsets.len() {
            self.rebuild_instances(settings.instances)?;
        }
        if settings.animate && self.slots.iter().any(|s| s.animate.is_none()) {
            bail!("animate was off when this renderer was made; make a new renderer to animate");
        }
        if settings.shadow_map_size != self.shadow_map.size() {
            self.rebuild_shadow_map(settings.shadow_map_size)?;
        }
        if needs_volume(settings) {
            for i in 0..self.slots.len() {
                let slot = &self.slots[i];
                let grid = Self::grid_for(settings, camera, slot.volume_bounds, slot.hair_radius, self.height);
                // An automatic resolution changes with every zoom step; rebuilding the volumes
                // costs more than a frame, so keep them until the voxel size is off by 25%.
                let ratio = grid.voxel / slot.volume.grid.voxel;
                let close = settings.volume_resolution == 0 && (0.8..1.25).contains(&ratio);
                if grid != slot.volume.grid && !close {
                    self.rebuild_volume(i, grid)?;
                }
            }
        }
        let time = self.frame_index as f32 / 60.0;
        self.slots.iter_mut().for_each(|s| s.scene.time = time);
        self.frame_index += 1;
        loop {
            let output = self.render_once(settings, camera, submission, readback)?;
            if output.ppll.is_none() {
                return Ok(output);
            }
            let fragments = output.ppll.map_or(0, |p| p.fragments);
            let old: Vec<u64> = self.pool.chunks.iter().map(|c| c.raw.as_raw()).collect();
            let generation = self.pool.generation;
            let again = self.pool.adapt(&self.ctx, fragments)?;
            if self.pool.generation != generation {
                old.into_iter().for_each(|raw| self.states.forget_raw(raw));
                for slot in &self.slots {
                    slot.strands.bind_pool(&self.ctx, &self.pool);
                    slot.raymarch.bind_pool(&self.ctx, &self.pool);
                }
                self.resolve.rebind(&self.ctx, &self.pool);
            }
            if !again {
                return Ok(output);
            }
            log::info!("ppll: {fragments} fragments overflowed the pool; grew to {} and rendering again", self.pool.capacity);
        }
    }

    fn rebuild_instances(&mut self, count: u32) -> Result<()> {
        unsafe { self.ctx.device.device_wait_idle()? };
        self.offsets = lod::instance_offsets(count, self.scene_radius);
        for slot in &mut self.slots {
            let buffer = instance_buffer(&self.ctx, self.offsets.len())?;
            self.states.forget_buffer(&slot.instances);
            let mut old = std::mem::replace(&mut slot.instances, buffer);
            old.destroy(&self.ctx);
            slot.strands.bind_instances(&self.ctx, &slot.instances);
            slot.shadow.bind_instances(&self.ctx, &slot.instances);
            slot.raymarch.bind_instances(&self.ctx, &slot.instances);
        }
        let buffer = mesh_instance_buffer(&self.ctx, &self.offsets)?;
        self.states.forget_buffer(&self.mesh_instances);
        let mut old = std::mem::replace(&mut self.mesh_instances, buffer);
        old.destroy(&self.ctx);
        if let Some(m) = &self.meshes {
            m.bind_instances(&self.ctx, &self.mesh_instances);
        }
        self.update_crowd_sphere();
        Ok(())
    }

    /// The volume grid for this view (see `volume::choose_resolution`).
    fn grid_for(settings: &RenderSettings, camera: &Camera, bounds: (glam::Vec3, glam::Vec3), radius: f32, height: u32) -> VolumeGrid {
        if !needs_volume(settings) {
            // A placeholder: bound but never read.
            return VolumeGrid::around(bounds.0, bounds.1, 4);
        }
        let distance = (camera.eye - camera.target).length();
        let resolution = volume::choose_resolution(settings, radius, distance, camera.fov_y, height);
        VolumeGrid::around(bounds.0, bounds.1, resolution)
    }

    fn rebuild_volume(&mut self, index: usize, grid: VolumeGrid) -> Result<()> {
        unsafe { self.ctx.device.device_wait_idle()? };
        let volume = VolumeResources::new(&self.ctx, grid)?;
        let slot = &mut self.slots[index];
        let mut old = std::mem::replace(&mut slot.volume, volume);
        for image in [&old.counts, &old.tangent_sums, &old.density, &old.tangent, &old.occupancy, &old.transmittance] {
            self.states.forget_image(image);
        }
        self.states.forget_buffer(&old.info);
        let wanted_counts = old.counts_readback.is_some();
        old.destroy(&self.ctx);
        let (ctx, v, s) = (&self.ctx, &slot.volume, self.volume_sampler);
        slot.voxelize.bind_volume(ctx, v);
        slot.transmittance.bind_volume(ctx, v, s);
        slot.strands.bind_volume(ctx, v, s);
        slot.raymarch.bind_volume(ctx, v, s);
        slot.scene.volume = slot.volume.grid;
        if wanted_counts {
            self.read_voxel_counts(true)?;
        }
        Ok(())
    }

    /// Keep a host-visible copy of the first style's voxel counts after every voxelization
    /// (tests, tools).
    pub fn read_voxel_counts(&mut self, enable: bool) -> Result<()> {
        let volume = &mut self.slots[0].volume;
        if enable && volume.counts_readback.is_none() {
            volume.counts_readback = Some(counts_readback(&self.ctx, &volume.grid)?);
        }
        Ok(())
    }

    /// The first style's counts of the last voxelization (x fastest), if `read_voxel_counts` is on.
    pub fn voxel_counts(&self) -> Result<Option<Vec<u32>>> {
        let volume = &self.slots[0].volume;
        match &volume.counts_readback {
            Some(b) => Ok(Some(bytemuck::cast_slice(&b.mapped()?[..(volume.grid.voxels() * 4) as usize]).to_vec())),
            None => Ok(None),
        }
    }

    /// The first style's volume grid.
    pub fn volume_grid(&self) -> VolumeGrid {
        self.slots[0].volume.grid
    }

    fn rebuild_shadow_map(&mut self, size: u32) -> Result<()> {
        unsafe { self.ctx.device.device_wait_idle()? };
        let map = ShadowMap::new(&self.ctx, size)?;
        self.states.forget_image(&self.shadow_map.map);
        let mut old = std::mem::replace(&mut self.shadow_map, map);
        old.destroy(&self.ctx);
        for slot in &self.slots {
            slot.strands.bind_shadow_map(&self.ctx, &self.shadow_map);
        }
        if let Some(m) = &self.meshes {
            m.bind_shadow_map(&self.ctx, &self.shadow_map);
        }
        Ok(())
    }

    fn render_once(
        &mut self,
        settings: &RenderSettings,
        camera: &Camera,
        submission: Submission,
        readback: bool,
    ) -> Result<FrameOutput> {
        let ctx = self.ctx.clone();
        let background = settings.background.map(uniforms::srgb_to_linear);
        // Each style and copy picks its level, which decides which paths run for it:
        // nothing is drawn twice for nothing.
        let mut lists = Vec::with_capacity(self.slots.len());
        for slot in &mut self.slots {
            slot.scene.pool_capacity = self.pool.capacity as u32;
            slot.scene.pool_chunk_nodes = self.pool.chunk_nodes as u32;
            let mut style_settings;
            let settings_here = match slot.width {
                Some(w) => {
                    style_settings = settings.clone();
                    style_settings.edit(|d| d.strand_width = w)?;
                    &style_settings
                }
                None => settings,
            };
            let frame_uniforms = FrameUniforms::new(camera, settings_here, &slot.hints, &slot.scene, self.width, self.height);
            slot.uniforms.mapped_mut()?[..std::mem::size_of::<FrameUniforms>()].copy_from_slice(bytemuck::bytes_of(&frame_uniforms));
            let list = lod::instance_lists(settings, camera.eye, slot.hair_center, slot.hair_radius, camera.fov_y, &self.offsets);
            let n = list.entries.len();
            slot.instances.mapped_mut()?[..n * 16].copy_from_slice(bytemuck::cast_slice(&list.entries));
            let line = line_width_for(&ctx, settings, slot.width.unwrap_or(settings.strand_width));
            lists.push((list, line));
            if let Some(b) = &slot.volume.counts_readback {
                if b.size != slot.volume.grid.voxels() * 4 {
                    let mut old = slot.volume.counts_readback.take().unwrap();
                    old.destroy(&ctx);
                    slot.volume.counts_readback = Some(counts_readback(&ctx, &slot.volume.grid)?);
                }
            }
        }
        self.targets.counters.mapped_mut()?.fill(0);
        let raster_styles = |i: usize| lists[i].0.raster > 0;
        let volume_styles = |i: usize| lists[i].0.volume > 0;
        let any_raster = (0..lists.len()).any(raster_styles);
        let any_raymarch = (0..lists.len()).any(volume_styles);
        let strand_volume = settings.shadows == ShadowMode::Volume || settings.ambient_occlusion;
        // A style's volume is built when its raymarched copies or its strands' effects read it.
        let uses_volume = |i: usize| volume_styles(i) || (raster_styles(i) && strand_volume);
        let any_volume = (0..lists.len()).any(uses_volume);
        let volume_shadows = |i: usize| {
            (raster_styles(i) && settings.shadows == ShadowMode::Volume) || (volume_styles(i) && settings.shadows != ShadowMode::None)
        };
        let use_list = any_raymarch || (any_raster && settings.transparency);
        let has_meshes = self.meshes.is_some();
        // The map serves ADSM strands, and the meshes whatever the strands use.
        let shadow_map = settings.shadows != ShadowMode::None
            && ((settings.shadows == ShadowMode::Adsm && any_raster) || has_meshes);
        let mesh_instances = (&self.mesh_instances, self.offsets.len() as u32);

        let mut frame = FrameRecorder::new(&ctx, &mut self.profiler, &mut self.states, submission);
        if settings.animate {
            frame.begin_pass("animate")?;
            for slot in &self.slots {
                if let Some(animate) = &slot.animate {
                    animate.add(&mut frame, &slot.geometry, &slot.uniforms)?;
                }
            }
            frame.end_pass()?;
        }
        if shadow_map {
            // Two-texel lines: the map stores the first occluder, not coverage, and wider lines
            // leave fewer gaps between strands for the filter taps to fall through.
            let shadow_line = if ctx.wide_lines { 2.0f32.min(ctx.line_width_range[1]) } else { 1.0 };
            frame.begin_pass("shadow_map")?;
            let mut first = true;
            for (i, slot) in self.slots.iter().enumerate() {
                let (list, _) = &lists[i];
                if settings.shadows == ShadowMode::Adsm && list.raster > 0 {
                    let n = list.entries.len() as u32;
                    slot.shadow.add(&mut frame, &self.shadow_map, &slot.geometry, &slot.uniforms, (&slot.instances, n), shadow_line, first)?;
                    first = false;
                }
            }
            if let Some(m) = &self.meshes {
                m.add_shadow(&mut frame, &self.shadow_map, &self.slots[0].uniforms, mesh_instances, first)?;
            }
            frame.end_pass()?;
        }
        if any_volume {
            frame.begin_pass("voxelize")?;
            for (i, slot) in self.slots.iter().enumerate() {
                if uses_volume(i) {
                    slot.voxelize.add(&mut frame, &slot.geometry, &slot.uniforms, &slot.volume, settings.voxelization)?;
                }
            }
            frame.end_pass()?;
            if settings.transmittance_cache && (0..lists.len()).any(|i| uses_volume(i) && volume_shadows(i)) {
                frame.begin_pass("transmittance")?;
                for (i, slot) in self.slots.iter().enumerate() {
                    if uses_volume(i) && volume_shadows(i) {
                        slot.transmittance.add(&mut frame, &slot.uniforms, &slot.volume)?;
                    }
                }
                frame.end_pass()?;
            }
        }
        clear::add(&mut frame, &self.targets, has_meshes)?;
        if use_list {
            self.pool.add_clear(&mut frame)?;
        }
        if let Some(m) = &self.meshes {
            m.add(&mut frame, &self.targets, &self.slots[0].uniforms, mesh_instances, &self.shadow_map)?;
        }
        if any_raster {
            frame.begin_pass("strands")?;
            for (i, slot) in self.slots.iter().enumerate() {
                let (list, line) = &lists[i];
                if list.raster == 0 {
                    continue;
                }
                slot.strands.add(
                    &mut frame,
                    &self.targets,
                    &slot.geometry,
                    &slot.uniforms,
                    (&slot.instances, list.raster),
                    &self.shadow_map,
                    &self.pool,
                    &slot.volume,
                    settings.transparency,
                    *line,
                )?;
            }
            frame.end_pass()?;
        }
        if any_raymarch {
            frame.begin_pass("raymarch")?;
            for (i, slot) in self.slots.iter().enumerate() {
                let (list, _) = &lists[i];
                if list.volume > 0 {
                    let instances = (&slot.instances, list.raster, list.volume);
                    slot.raymarch.add(&mut frame, &self.targets, &slot.uniforms, instances, &self.pool, &slot.volume)?;
                }
            }
            frame.end_pass()?;
        }
        if use_list {
            self.resolve.add(&mut frame, &self.targets, &self.slots[0].uniforms, &self.pool)?;
        }
        self.composite.add(&mut frame, &self.targets, background, has_meshes)?;
        if readback {
            readback::add(&mut frame, &self.targets)?;
        } else {
            frame.barrier(&[graph::buffer(&self.targets.counters, graph::Use::HostRead)])?;
        }
        let (passes, frame_ms) = frame.finish()?;

        let counters: &[u32] = bytemuck::cast_slice(&self.targets.counters.mapped()?[..16]);
        let hair_pixels = counters[0] as u64;
        let volume = any_volume.then(|| {
            // The figures of the first style that used its volume.
            let slot = &self.slots[(0..lists.len()).find(|&i| uses_volume(i)).unwrap_or(0)];
            let (rays, samples) = (counters[2] as u64, counters[3] as u64);
            let bytes = (0..lists.len()).filter(|&i| uses_volume(i)).flat_map(|i| self.slots[i].volume.memory()).map(|(_, b)| b).sum();
            VolumeStats {
                resolution: slot.volume.grid.dims.to_array(),
                voxel_size: slot.volume.grid.voxel,
                bytes,
                rays,
                samples_per_ray: if rays > 0 { samples as f64 / rays as f64 } else { 0.0 },
                plain_samples_per_ray: slot.volume.grid.raymarch_step(0).1,
            }
        });
        let ppll = use_list.then(|| {
            let fragments = counters[1] as u64;
            PpllStats {
                fragments,
                capacity: self.pool.capacity,
                dropped: fragments.saturating_sub(self.pool.capacity),
                grows: self.pool.grows,
                shrinks: self.pool.shrinks,
            }
        });
        let pixels = if readback {
            let bytes = self.width as usize * self.height as usize * 4;
            Some(self.targets.readback.mapped()?[..bytes].to_vec())
        } else {
            None
        };
        let mut lod = LodStats::default();
        for (list, _) in lists {
            lod.raster_instances += list.raster;
            lod.volume_instances += list.volume;
            lod.style_levels.push(list.levels.clone());
            lod.levels.extend(list.levels);
        }
        Ok(FrameOutput { passes, frame_ms, hair_pixels, ppll, volume, lod, pixels })
    }

    /// Record into `cmd` (a command buffer the caller submits, after the last `render`) the
    /// barrier that makes the output image a transfer source, and return the image and its
    /// size. The renderer's tracked state follows, so the next frame orders its writes after
    /// the caller's read (the viewer's blit into the swapchain).
    pub fn output_for_transfer(&mut self, cmd: vk::CommandBuffer) -> (vk::Image, vk::Extent2D) {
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
            add(slot.volume.memory());
            if let Some(a) = &slot.animate {
                add(a.memory());
            }
            add(vec![("frame_uniforms", slot.uniforms.size), ("instances", slot.instances.size)]);
        }
        if let Some(m) = &self.meshes {
            add(m.memory());
        }
        out
    }

    pub fn ppll_capacity(&self) -> u64 {
        self.pool.capacity
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        let ctx = self.ctx.clone();
        unsafe {
            let _ = ctx.device.device_wait_idle();
        }
        for slot in &mut self.slots {
            slot.destroy(&ctx);
        }
        if let Some(m) = &mut self.meshes {
            m.destroy(&ctx);
        }
        self.mesh_instances.destroy(&ctx);
        self.resolve.destroy(&ctx);
        self.composite.destroy(&ctx);
        self.shadow_map.destroy(&ctx);
        self.pool.destroy(&ctx);
        unsafe { ctx.device.destroy_sampler(self.volume_sampler, None) };
        self.profiler.destroy(&ctx);
        self.targets.destroy(&ctx);
    }
}
