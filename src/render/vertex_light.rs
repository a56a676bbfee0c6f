//! The vertex light cache: each strand vertex's shadow and ambient occlusion for a style's
//! first rasterized copy (the nearest, which draws the most), as the compute rasterizer lit
//! it, read back while nothing that light reads changes. The light (ADSM's shadow-map taps,
//! the AO volume's lookup) depends on the hair, the light, the shadow map and the volume, not
//! on where the camera looks from; lighting each drawn vertex took the bear at 8 radii
//! (240,000 short strands) two fifths of its strands pass (144 against 85 ms read back). A static frame reads the cache, as it
//! keeps its shadow map and its volume.
//!
//! A frame whose light changed (or that draws vertices the cache lacks: more strands, other
//! chords) lights its vertices as it draws them and stores them (`LightCache::Store`); the
//! frames after it draw from the cache (`LightCache::Read`) with no light code in their walk.
//! Moving hair, further copies of a crowd and volume light marched per vertex
//! (`transmittance_cache=off`, which reads the camera) are lit as they are drawn.
//!
//! The cache is a texel buffer the compute rasterizer binds (shaders/strands/vertex_light.glsl).

use super::uniforms::FrameUniforms;
use crate::gpu::{Buffer, GpuContext};
use anyhow::Result;
use ash::vk;
use gpu_allocator::MemoryLocation;

/// Bytes per strand point: one word, the shadow and AO as 16-bit fixed point.
pub const BYTES_PER_POINT: u64 = 4;

/// What the first rasterized copy does with the cache this frame (rasterize.comp's
/// `light_cache`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LightCache {
    /// Light every vertex as it is drawn.
    Off,
    /// Light the vertices as they are drawn and store them.
    Store,
    /// Read every vertex's light from the cache.
    Read,
}

impl LightCache {
    /// The value rasterize.comp reads.
    pub fn shader_value(self) -> u32 {
        use crate::shader_interface::light_cache as L;
        match self {
            LightCache::Off => L::OFF,
            LightCache::Store => L::STORE,
            LightCache::Read => L::READ,
        }
    }
}

/// What a frame's first rasterized copy draws whose light the cache holds: the light's inputs
/// (`key`), the strands drawn (a prefix) and the segments per chord, which decide which
/// vertices are drawn.
#[derive(Clone, Copy, Debug)]
pub struct VertexLightDraw {
    pub key: VertexLightKey,
    pub strands: u32,
    pub segments_per_chord: u32,
}

/// Everything a vertex's light reads besides the hair's static buffers and what a frame
/// redraws (the shadow map, the volume and its lighting: `VertexLightCache::plan`): the
/// uniforms as the light reads them (`light_inputs`) and the lit copy's offset.
#[derive(Clone, Copy, Debug)]
pub struct VertexLightKey {
    uniforms: FrameUniforms,
    copy_offset: [f32; 3],
}

impl PartialEq for VertexLightKey {
    fn eq(&self, other: &Self) -> bool {
        bytemuck::bytes_of(&self.uniforms) == bytemuck::bytes_of(&other.uniforms) && self.copy_offset == other.copy_offset
    }
}

impl VertexLightKey {
    pub fn new(uniforms: &FrameUniforms, copy_offset: [f32; 3]) -> VertexLightKey {
        VertexLightKey { uniforms: light_inputs(uniforms), copy_offset }
    }
}

/// The uniforms as a vertex's light reads them from the cached volumes: without the view,
/// the eye and the view direction, the level of detail's target (only drawing reads them),
/// the clock and the pool's size. What the camera sets that the light does read stays: the
/// ADSM density and the shadow map's gap and line width follow the strands' width where the
/// hair is.
pub fn light_inputs(uniforms: &FrameUniforms) -> FrameUniforms {
    let mut u = super::style::lighting_inputs(uniforms);
    u.view_proj = [0.0; 16];
    u.eye = [0.0; 4];
    u.view_forward = [0.0; 4];
    u.lod[1] = 0.0;
    u
}

pub struct VertexLightCache {
    /// One word per strand point.
    pub buffer: Buffer,
    /// What the cache holds (`None`: nothing, or a frame that stored it has not run).
    filled: Option<VertexLightDraw>,
}

impl VertexLightCache {
    pub fn new(ctx: &GpuContext, points: usize) -> Result<VertexLightCache> {
        let bytes = points.max(1) as u64 * BYTES_PER_POINT;
        let buffer = Buffer::new(ctx, "vertex light", bytes, vk::BufferUsageFlags::STORAGE_TEXEL_BUFFER, MemoryLocation::GpuOnly)?
            .with_texel_view(ctx, vk::Format::R32_UINT)?;
        Ok(VertexLightCache { buffer, filled: None })
    }

    /// What this frame does with the cache to draw `draw` (`None`: a frame that lights every
    /// vertex): read it where it holds the vertices `draw` draws under the same light and this
    /// frame redraws nothing the light reads (`redrawn`: the shadow map, the volume or its
    /// lighting), else store them.
    pub fn plan(&self, draw: Option<&VertexLightDraw>, redrawn: bool) -> LightCache {
        let Some(draw) = draw else { return LightCache::Off };
        match &self.filled {
            Some(held) if !redrawn && held.key == draw.key && held.segments_per_chord == draw.segments_per_chord && draw.strands <= held.strands => LightCache::Read,
            _ => LightCache::Store,
        }
    }

    /// Forget what the cache holds (before recording a frame that may write it).
    pub fn forget(&mut self) -> Option<VertexLightDraw> {
        self.filled.take()
    }

    /// Record what the cache holds once a frame has run: what it stored (`Store`), or what it
    /// held before (`held`) where the frame read it.
    pub fn set_filled(&mut self, filled: Option<VertexLightDraw>) {
        self.filled = filled;
    }

    pub fn memory(&self) -> (&'static str, u64) {
        ("vertex_light", self.buffer.size)
    }
}
