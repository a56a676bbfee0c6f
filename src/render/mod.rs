//! Techniques and frame assembly. Each pass lives in its own file and states what it reads
//! and writes; `Renderer::render` puts a frame together from them.

pub mod animate;
pub mod camera;
pub mod clear;
pub mod composite;
pub mod geometry;
pub mod graph;
pub mod lod;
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
use shadow_map::ShadowMapPass;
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
    /// Each instance's level (0 strands .. 1 volume).
    pub levels: Vec<f32>,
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

/// The renderer for one hair style into one view size.
pub struct Renderer {
    ctx: Arc<GpuContext>,
    pub width: u32,
    pub height: u32,
    pub geometry: HairGeometry,
    targets: Targets,
    uniforms: Buffer,
    shadow: ShadowMapPass,
    pool: PpllPool,
    strands: strands::StrandPass,
    resolve: ResolvePass,
    composite: composite::CompositePass,
    volume: VolumeResources,
    volume_sampler: vk::Sampler,
    voxelize: VoxelizePass,
    transmittance: TransmittancePass,
    raymarch: raymarch::RaymarchPass,
    animate: Option<animate::AnimatePass>,
    /// The volume's bounds: the hair's, grown by the animation's reach.
    volume_bounds: (glam::Vec3, glam::Vec3),
    /// Where the copies of the style stand (one at the origin when `instances` is 1).
    offsets: Vec<glam::Vec3>,
    /// This frame's instance lists, host-written each frame.
    instances: Buffer,
    hair_radius: f32,
    frame_index: u64,
    profiler: Profiler,
    states: ResourceStates,
    hints: ShadingHints,
    scene: SceneInfo,
}

/// Whether a frame with these settings may read the volume.
pub fn needs_volume(settings: &RenderSettings) -> bool {
    settings.renderer != RendererKind::Raster || settings.shadows == ShadowMode::Volume || settings.ambient_occlusion
}

/// The sphere a camera should frame for `hair` drawn with these settings (its copies too).
pub fn framing_sphere(hair: &PreparedHair, settings: &RenderSettings) -> (glam::Vec3, f32) {
    lod::crowd_sphere(hair.center, hair.radius, &lod::instance_offsets(settings.instances, hair.radius))
}

fn instance_buffer(ctx: &GpuContext, count: usize) -> Result<Buffer> {
    Buffer::new(ctx, "instances", (2 * count.max(1) * 16) as u64, vk::BufferUsageFlags::STORAGE_BUFFER, MemoryLocation::CpuToGpu)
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
    if !ctx.wide_lines {
        return 1.0;
    }
    let width = if settings.antialiasing {
        settings.strand_width.ceil() + 2.0
    } else {
        settings.strand_width.round().max(1.0)
    };
    width.clamp(ctx.line_width_range[0], ctx.line_width_range[1])
}

impl Renderer {
    /// `settings` and `camera` size the first linked-list pool; later frames adapt it.
    pub fn new(
        ctx: Arc<GpuContext>,
        hair: &PreparedHair,
        hints: &ShadingHints,
        settings: &RenderSettings,
        camera: &Camera,
        width: u32,
        height: u32,
    ) -> Result<Renderer> {
        let max = ctx.properties.limits.max_image_dimension2_d;
        if width == 0 || height == 0 || width > max || height > max {
            bail!("a {width}x{height} view is outside what {} supports (1..={max})", ctx.device_name);
        }
        let geometry = HairGeometry::new(&ctx, hair)?;
        let targets = Targets::new(&ctx, width, height)?;
        let uniforms = Buffer::new(
            &ctx,
            "frame uniforms",
            std::mem::size_of::<FrameUniforms>() as u64,
            vk::BufferUsageFlags::UNIFORM_BUFFER,
            MemoryLocation::CpuToGpu,
        )?;
        let initial_nodes = match settings.ppll_nodes {
            // The raymarcher leaves at most one fragment per pixel.
            0 if settings.renderer == RendererKind::Raymarch => width as u64 * height as u64,
            0 => ppll::estimate_fragments(
                &hair.positions,
                &hair.indices,
                camera.view_projection(),
                width,
                height,
                settings.strand_width + 1.0,
            ),
            n => n as u64,
        };
        let pool = PpllPool::new(&ctx, width, height, initial_nodes)?;
        let offsets = lod::instance_offsets(settings.instances, hair.radius);
        let instances = instance_buffer(&ctx, offsets.len())?;
        let shadow = ShadowMapPass::new(&ctx, &geometry, &uniforms, &instances, settings.shadow_map_size)?;
        let reach = if settings.animate { settings.animation_amplitude * hair.radius } else { 0.0 };
        let volume_bounds = (hair.bounds_min - glam::Vec3::splat(reach), hair.bounds_max + glam::Vec3::splat(reach));
        let grid = Self::grid_for(settings, camera, volume_bounds, hair.radius, height);
        let volume = VolumeResources::new(&ctx, grid)?;
        let volume_sampler = volume::create_sampler(&ctx)?;
        let strands = strands::StrandPass::new(&ctx, &geometry, &uniforms, &instances, &shadow, &pool, &volume, volume_sampler)?;
        let resolve = ResolvePass::new(&ctx, &targets, &uniforms, &pool)?;
        let composite = composite::CompositePass::new(&ctx, &targets)?;
        let voxelize = VoxelizePass::new(&ctx, &geometry, &uniforms, &volume)?;
        let transmittance = TransmittancePass::new(&ctx, &uniforms, &volume, volume_sampler)?;
        let raymarch = raymarch::RaymarchPass::new(&ctx, &uniforms, &targets, &instances, &pool, &volume, volume_sampler)?;
        let animate = if settings.animate {
            Some(animate::AnimatePass::new(&ctx, hair, &geometry, &uniforms)?)
        } else {
            None
        };
        let profiler = Profiler::new(&ctx, 24)?;
        let base_thickness = hair.positions.iter().map(|p| p[3]).fold(0.0f32, f32::max);
        let (crowd_center, crowd_radius) = lod::crowd_sphere(hair.center, hair.radius, &offsets);
        let scene = SceneInfo {
            center: crowd_center,
            radius: crowd_radius,
            hair_radius: hair.radius,
            base_thickness: if base_thickness > 0.0 { base_thickness } else { 1.0 },
            pool_capacity: 0,
            pool_chunk_nodes: 0,
            volume: volume.grid,
            volume_color: mean_color(&hair.colors),
            time: 0.0,
        };
        Ok(Renderer {
            ctx,
            width,
            height,
            geometry,
            targets,
            uniforms,
            shadow,
            pool,
            strands,
            resolve,
            composite,
            volume,
            volume_sampler,
            voxelize,
            transmittance,
            raymarch,
            animate,
            volume_bounds,
            offsets,
            instances,
            hair_radius: hair.radius,
            frame_index: 0,
            profiler,
            states: ResourceStates::default(),
            hints: hints.clone(),
            scene,
        })
    }

    pub fn context(&self) -> &Arc<GpuContext> {
        &self.ctx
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
        if settings.animate && self.animate.is_none() {
            bail!("animate was off when this renderer was made; make a new renderer to animate");
        }
        if settings.shadow_map_size != self.shadow.size() {
            self.rebuild_shadow_map(settings.shadow_map_size)?;
        }
        if needs_volume(settings) {
            let grid = Self::grid_for(settings, camera, self.volume_bounds, self.hair_radius, self.height);
            // An automatic resolution changes with every zoom step; rebuilding the volumes
            // costs more than a frame, so keep them until the voxel size is off by 25%.
            let ratio = grid.voxel / self.volume.grid.voxel;
            let close = settings.volume_resolution == 0 && (0.8..1.25).contains(&ratio);
            if grid != self.volume.grid && !close {
                self.rebuild_volume(grid)?;
            }
        }
        self.scene.time = self.frame_index as f32 / 60.0;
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
                self.strands.bind_pool(&self.ctx, &self.pool);
                self.resolve.rebind(&self.ctx, &self.pool);
                self.raymarch.bind_pool(&self.ctx, &self.pool);
            }
            if !again {
                return Ok(output);
            }
            log::info!("ppll: {fragments} fragments overflowed the pool; grew to {} and rendering again", self.pool.capacity);
        }
    }

    fn rebuild_instances(&mut self, count: u32) -> Result<()> {
        unsafe { self.ctx.device.device_wait_idle()? };
        self.offsets = lod::instance_offsets(count, self.hair_radius);
        let buffer = instance_buffer(&self.ctx, self.offsets.len())?;
        self.states.forget_buffer(&self.instances);
        let mut old = std::mem::replace(&mut self.instances, buffer);
        old.destroy(&self.ctx);
        self.strands.bind_instances(&self.ctx, &self.instances);
        self.shadow.bind_instances(&self.ctx, &self.instances);
        self.raymarch.bind_instances(&self.ctx, &self.instances);
        let (c, r) = lod::crowd_sphere(self.scene.center, self.hair_radius, &self.offsets);
        self.scene.center = c;
        self.scene.radius = r;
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

    fn rebuild_volume(&mut self, grid: VolumeGrid) -> Result<()> {
        unsafe { self.ctx.device.device_wait_idle()? };
        let volume = VolumeResources::new(&self.ctx, grid)?;
        let mut old = std::mem::replace(&mut self.volume, volume);
        for image in [&old.counts, &old.tangent_sums, &old.density, &old.tangent, &old.occupancy, &old.transmittance] {
            self.states.forget_image(image);
        }
        self.states.forget_buffer(&old.info);
        old.destroy(&self.ctx);
        let (ctx, v, s) = (&self.ctx, &self.volume, self.volume_sampler);
        self.voxelize.bind_volume(ctx, v);
        self.transmittance.bind_volume(ctx, v, s);
        self.strands.bind_volume(ctx, v, s);
        self.raymarch.bind_volume(ctx, v, s);
        self.scene.volume = self.volume.grid;
        Ok(())
    }

    /// Keep a host-visible copy of the voxel counts after every voxelization (tests, tools).
    pub fn read_voxel_counts(&mut self, enable: bool) -> Result<()> {
        if enable && self.volume.counts_readback.is_none() {
            self.volume.counts_readback = Some(Buffer::new(
                &self.ctx,
                "voxel counts readback",
                self.volume.grid.voxels() * 4,
                vk::BufferUsageFlags::TRANSFER_DST,
                MemoryLocation::GpuToCpu,
            )?);
        }
        Ok(())
    }

    /// The counts of the last voxelization (x fastest), if `read_voxel_counts` is on.
    pub fn voxel_counts(&self) -> Result<Option<Vec<u32>>> {
        match &self.volume.counts_readback {
            Some(b) => Ok(Some(bytemuck::cast_slice(&b.mapped()?[..(self.volume.grid.voxels() * 4) as usize]).to_vec())),
            None => Ok(None),
        }
    }

    pub fn volume_grid(&self) -> VolumeGrid {
        self.volume.grid
    }

    fn rebuild_shadow_map(&mut self, size: u32) -> Result<()> {
        unsafe { self.ctx.device.device_wait_idle()? };
        let shadow = ShadowMapPass::new(&self.ctx, &self.geometry, &self.uniforms, &self.instances, size)?;
        self.states.forget_image(&self.shadow.map);
        let mut old = std::mem::replace(&mut self.shadow, shadow);
        old.destroy(&self.ctx);
        self.strands.bind_shadow_map(&self.ctx, &self.shadow);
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
        self.scene.pool_capacity = self.pool.capacity as u32;
        self.scene.pool_chunk_nodes = self.pool.chunk_nodes as u32;
        let frame_uniforms = FrameUniforms::new(camera, settings, &self.hints, &self.scene, self.width, self.height);
        self.uniforms.mapped_mut()?[..std::mem::size_of::<FrameUniforms>()]
            .copy_from_slice(bytemuck::bytes_of(&frame_uniforms));
        self.targets.counters.mapped_mut()?.fill(0);

        let line_width = drawn_line_width(&ctx, settings);
        let background = settings.background.map(uniforms::srgb_to_linear);
        // Each instance's level decides which paths run: nothing is drawn twice for nothing.
        let hair_center = self.scene.center;
        let lists = lod::instance_lists(settings, camera.eye, hair_center, self.hair_radius, camera.fov_y, &self.offsets);
        let n = lists.entries.len();
        self.instances.mapped_mut()?[..n * 16].copy_from_slice(bytemuck::cast_slice(&lists.entries));
        let raster = lists.raster > 0;
        let raymarching = lists.volume > 0;
        let use_list = raymarching || settings.transparency;
        let use_volume = raymarching || (raster && (settings.shadows == ShadowMode::Volume || settings.ambient_occlusion));
        let volume_shadows = (raster && settings.shadows == ShadowMode::Volume) || (raymarching && settings.shadows != ShadowMode::None);
        if let Some(b) = &self.volume.counts_readback {
            if b.size != self.volume.grid.voxels() * 4 {
                let mut old = self.volume.counts_readback.take().unwrap();
                old.destroy(&ctx);
                self.read_voxel_counts(true)?;
            }
        }

        let mut frame = FrameRecorder::new(&ctx, &mut self.profiler, &mut self.states, submission);
        if let (true, Some(animate)) = (settings.animate, &self.animate) {
            animate.add(&mut frame, &self.geometry, &self.uniforms)?;
        }
        if settings.shadows == ShadowMode::Adsm && raster {
            // Two-texel lines: the map stores the first occluder, not coverage, and wider lines
            // leave fewer gaps between strands for the filter taps to fall through.
            let shadow_line = if ctx.wide_lines { 2.0f32.min(ctx.line_width_range[1]) } else { 1.0 };
            self.shadow.add(&mut frame, &self.geometry, &self.uniforms, (&self.instances, n as u32), shadow_line)?;
        }
        if use_volume {
            self.voxelize.add(&mut frame, &self.geometry, &self.uniforms, &self.volume, settings.voxelization)?;
            if volume_shadows && settings.transmittance_cache {
                self.transmittance.add(&mut frame, &self.uniforms, &self.volume)?;
            }
        }
        clear::add(&mut frame, &self.targets)?;
        if use_list {
            self.pool.add_clear(&mut frame)?;
        }
        if raster {
            self.strands.add(
                &mut frame,
                &self.targets,
                &self.geometry,
                &self.uniforms,
                (&self.instances, lists.raster),
                &self.shadow,
                &self.pool,
                &self.volume,
                settings.transparency,
                line_width,
            )?;
        }
        if raymarching {
            self.raymarch.add(&mut frame, &self.targets, &self.uniforms, (&self.instances, lists.raster, lists.volume), &self.pool, &self.volume)?;
        }
        if use_list {
            self.resolve.add(&mut frame, &self.targets, &self.uniforms, &self.pool)?;
        }
        self.composite.add(&mut frame, &self.targets, background)?;
        if readback {
            readback::add(&mut frame, &self.targets)?;
        } else {
            frame.barrier(&[graph::buffer(&self.targets.counters, graph::Use::HostRead)])?;
        }
        let (passes, frame_ms) = frame.finish()?;

        let counters: &[u32] = bytemuck::cast_slice(&self.targets.counters.mapped()?[..16]);
        let hair_pixels = counters[0] as u64;
        let volume = use_volume.then(|| {
            let (rays, samples) = (counters[2] as u64, counters[3] as u64);
            VolumeStats {
                resolution: self.volume.grid.dims.to_array(),
                voxel_size: self.volume.grid.voxel,
                bytes: self.volume.memory().iter().map(|(_, b)| b).sum(),
                rays,
                samples_per_ray: if rays > 0 { samples as f64 / rays as f64 } else { 0.0 },
                plain_samples_per_ray: self.volume.grid.raymarch_step(0).1,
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
        let lod = LodStats { levels: lists.levels, raster_instances: lists.raster, volume_instances: lists.volume };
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

    /// GPU memory by resource, in bytes.
    pub fn memory(&self) -> Vec<(&'static str, u64)> {
        let mut out = self.geometry.memory();
        out.extend(self.targets.memory());
        out.extend(self.pool.memory());
        out.extend(self.shadow.memory());
        out.extend(self.volume.memory());
        if let Some(a) = &self.animate {
            out.extend(a.memory());
        }
        out.push(("frame_uniforms", self.uniforms.size));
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
        self.strands.destroy(&ctx);
        self.resolve.destroy(&ctx);
        self.composite.destroy(&ctx);
        self.shadow.destroy(&ctx);
        self.pool.destroy(&ctx);
        self.voxelize.destroy(&ctx);
        self.transmittance.destroy(&ctx);
        self.raymarch.destroy(&ctx);
        if let Some(a) = &mut self.animate {
            a.destroy(&ctx);
        }
        self.volume.destroy(&ctx);
        unsafe { ctx.device.destroy_sampler(self.volume_sampler, None) };
        self.profiler.destroy(&ctx);
        self.uniforms.destroy(&ctx);
        self.instances.destroy(&ctx);
        self.targets.destroy(&ctx);
        self.geometry.destroy(&ctx);
    }
}
