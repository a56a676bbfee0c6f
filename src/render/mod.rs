//! Techniques and frame assembly. Each pass lives in its own file and states what it reads
//! and writes; `Renderer::render` puts a frame together from them.

pub mod camera;
pub mod composite;
pub mod geometry;
pub mod graph;
pub mod readback;
pub mod strands;
pub mod targets;
pub mod uniforms;

use crate::gpu::{Buffer, GpuContext, Profiler};
use crate::hair::{PreparedHair, ShadingHints};
use crate::settings::{RenderSettings, RendererKind};
use anyhow::{bail, Result};
use ash::vk;
use camera::Camera;
use geometry::HairGeometry;
use gpu_allocator::MemoryLocation;
use graph::{FrameRecorder, ResourceStates};
use std::sync::Arc;
use targets::Targets;
use uniforms::FrameUniforms;

pub use graph::Submission;

/// What one rendered frame produced.
#[derive(Clone, Debug)]
pub struct FrameOutput {
    /// (pass, GPU milliseconds) in execution order.
    pub passes: Vec<(&'static str, f64)>,
    /// GPU time of the frame: the sum of its passes.
    pub frame_ms: f64,
    /// Pixels that hair covers.
    pub hair_pixels: u64,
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
    strands: strands::StrandPass,
    composite: composite::CompositePass,
    profiler: Profiler,
    states: ResourceStates,
    hints: ShadingHints,
}

impl Renderer {
    pub fn new(ctx: Arc<GpuContext>, hair: &PreparedHair, hints: &ShadingHints, width: u32, height: u32) -> Result<Renderer> {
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
        let strands = strands::StrandPass::new(&ctx, &geometry, &uniforms)?;
        let composite = composite::CompositePass::new(&ctx, &targets)?;
        let profiler = Profiler::new(&ctx, 16)?;
        Ok(Renderer {
            ctx,
            width,
            height,
            geometry,
            targets,
            uniforms,
            strands,
            composite,
            profiler,
            states: ResourceStates::default(),
            hints: hints.clone(),
        })
    }

    pub fn context(&self) -> &Arc<GpuContext> {
        &self.ctx
    }

    /// Render one frame with `camera`; read the image back if `readback`.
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
        let ctx = self.ctx.clone();
        let frame_uniforms = FrameUniforms::new(camera, settings, &self.hints, self.width, self.height);
        self.uniforms.mapped_mut()?[..std::mem::size_of::<FrameUniforms>()]
            .copy_from_slice(bytemuck::bytes_of(&frame_uniforms));
        self.targets.counters.mapped_mut()?.fill(0);

        let line_width = settings.strand_width.clamp(ctx.line_width_range[0], ctx.line_width_range[1]);
        let line_width = if ctx.wide_lines { line_width } else { 1.0 };
        let background = settings.background.map(uniforms::srgb_to_linear);

        let mut frame = FrameRecorder::new(&ctx, &mut self.profiler, &mut self.states, submission);
        self.strands.add(&mut frame, &self.targets, &self.geometry, &self.uniforms, line_width)?;
        self.composite.add(&mut frame, &self.targets, background)?;
        if readback {
            readback::add(&mut frame, &self.targets)?;
        } else {
            frame.barrier(&[graph::buffer(&self.targets.counters, graph::Use::HostRead)])?;
        }
        let (passes, frame_ms) = frame.finish()?;

        let counters: &[u32] = bytemuck::cast_slice(&self.targets.counters.mapped()?[..4]);
        let hair_pixels = counters[0] as u64;
        let pixels = if readback {
            let bytes = self.width as usize * self.height as usize * 4;
            Some(self.targets.readback.mapped()?[..bytes].to_vec())
        } else {
            None
        };
        Ok(FrameOutput { passes, frame_ms, hair_pixels, pixels })
    }

    /// GPU memory by resource, in bytes.
    pub fn memory(&self) -> Vec<(&'static str, u64)> {
        let mut out = self.geometry.memory();
        out.extend(self.targets.memory());
        out.push(("frame_uniforms", self.uniforms.size));
        out
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        let ctx = self.ctx.clone();
        unsafe {
            let _ = ctx.device.device_wait_idle();
        }
        self.strands.destroy(&ctx);
        self.composite.destroy(&ctx);
        self.profiler.destroy(&ctx);
        self.uniforms.destroy(&ctx);
        self.targets.destroy(&ctx);
        self.geometry.destroy(&ctx);
    }
}
