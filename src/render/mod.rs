//! Techniques and frame assembly. Each pass lives in its own file and states what it reads
//! and writes; `Renderer::render` puts a frame together from them.

pub mod camera;
pub mod clear;
pub mod composite;
pub mod geometry;
pub mod graph;
pub mod ppll;
pub mod readback;
pub mod shadow_map;
pub mod strands;
pub mod targets;
pub mod uniforms;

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
    profiler: Profiler,
    states: ResourceStates,
    hints: ShadingHints,
    scene: SceneInfo,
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
        let shadow = ShadowMapPass::new(&ctx, &geometry, &uniforms, settings.shadow_map_size)?;
        let strands = strands::StrandPass::new(&ctx, &geometry, &uniforms, &shadow, &pool)?;
        let resolve = ResolvePass::new(&ctx, &targets, &uniforms, &pool)?;
        let composite = composite::CompositePass::new(&ctx, &targets)?;
        let profiler = Profiler::new(&ctx, 16)?;
        let base_thickness = hair.positions.iter().map(|p| p[3]).fold(0.0f32, f32::max);
        let scene = SceneInfo {
            center: hair.center,
            radius: hair.radius,
            base_thickness: if base_thickness > 0.0 { base_thickness } else { 1.0 },
            pool_capacity: 0,
            pool_chunk_nodes: 0,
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
        if settings.renderer != RendererKind::Raster {
            bail!("renderer {:?} is not available yet", settings.renderer);
        }
        if settings.shadow_map_size != self.shadow.size() {
            self.rebuild_shadow_map(settings.shadow_map_size)?;
        }
        loop {
            let output = self.render_once(settings, camera, submission, readback)?;
            if !settings.transparency {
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
            }
            if !again {
                return Ok(output);
            }
            log::info!("ppll: {fragments} fragments overflowed the pool; grew to {} and rendering again", self.pool.capacity);
        }
    }

    fn rebuild_shadow_map(&mut self, size: u32) -> Result<()> {
        unsafe { self.ctx.device.device_wait_idle()? };
        let shadow = ShadowMapPass::new(&self.ctx, &self.geometry, &self.uniforms, size)?;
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
        let transparent = settings.transparency;

        let mut frame = FrameRecorder::new(&ctx, &mut self.profiler, &mut self.states, submission);
        if settings.shadows == ShadowMode::Adsm {
            // Two-texel lines: the map stores the first occluder, not coverage, and wider lines
            // leave fewer gaps between strands for the filter taps to fall through.
            let shadow_line = if ctx.wide_lines { 2.0f32.min(ctx.line_width_range[1]) } else { 1.0 };
            self.shadow.add(&mut frame, &self.geometry, &self.uniforms, shadow_line)?;
        }
        clear::add(&mut frame, &self.targets)?;
        if transparent {
            self.pool.add_clear(&mut frame)?;
        }
        self.strands.add(
            &mut frame,
            &self.targets,
            &self.geometry,
            &self.uniforms,
            &self.shadow,
            &self.pool,
            transparent,
            line_width,
        )?;
        if transparent {
            self.resolve.add(&mut frame, &self.targets, &self.uniforms, &self.pool)?;
        }
        self.composite.add(&mut frame, &self.targets, background)?;
        if readback {
            readback::add(&mut frame, &self.targets)?;
        } else {
            frame.barrier(&[graph::buffer(&self.targets.counters, graph::Use::HostRead)])?;
        }
        let (passes, frame_ms) = frame.finish()?;

        let counters: &[u32] = bytemuck::cast_slice(&self.targets.counters.mapped()?[..8]);
        let hair_pixels = counters[0] as u64;
        let ppll = transparent.then(|| {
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
        Ok(FrameOutput { passes, frame_ms, hair_pixels, ppll, pixels })
    }

    /// GPU memory by resource, in bytes.
    pub fn memory(&self) -> Vec<(&'static str, u64)> {
        let mut out = self.geometry.memory();
        out.extend(self.targets.memory());
        out.extend(self.pool.memory());
        out.extend(self.shadow.memory());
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
        self.profiler.destroy(&ctx);
        self.uniforms.destroy(&ctx);
        self.targets.destroy(&ctx);
        self.geometry.destroy(&ctx);
    }
}
