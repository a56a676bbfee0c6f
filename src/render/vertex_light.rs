//! The vertex light cache: each strand vertex's shadow and ambient occlusion for each of a
//! style's rasterized copies, as the compute rasterizer lit it, read back while nothing that
//! light reads changes. The light (ADSM's shadow-map taps, the AO volume's lookup) depends on
//! the hair, the light, the shadow map, the volume and where the copy stands, not on where the
//! camera looks from; lighting each drawn vertex took the bear at 8 radii (240,000 short
//! strands) two fifths of its strands pass (144 against 85 ms read back). A static frame reads
//! the cache, as it keeps its shadow map and its volume.
//!
//! A copy whose light changed (or that draws vertices its slot lacks: more strands, other
//! chords) lights its vertices as it draws them and stores them (`LightCache::Store`); the
//! frames after it draw from the cache (`LightCache::Read`) with no light code in their walk.
//! Each rasterized copy has its own slot of one word per strand point, as many slots as
//! `MAX_BYTES` holds (at least one): the copies past them, moving hair and volume light
//! marched per vertex (`transmittance_cache=off`, which reads the camera) are lit as they are
//! drawn.
//!
//! The cache is a texel buffer the compute rasterizer binds (shaders/strands/vertex_light.glsl);
//! each copy's mode is an entry of the style's instance buffer (`style::COPY_LIGHTS_AT`), and
//! the n-th rasterized copy's slot is the n-th.

use super::uniforms::FrameUniforms;
use crate::gpu::{Buffer, GpuContext};
use anyhow::Result;
use ash::vk;
use gpu_allocator::MemoryLocation;

/// Bytes per strand point: one word, the shadow and AO as 16-bit fixed point.
pub const BYTES_PER_POINT: u64 = 4;

/// Most bytes a style's cache takes for its copies' slots (a single copy's slot whatever its
/// size): 16 copies of the 800,000-point curly style, 42 of the ponytail's 394,640 points.
pub const MAX_BYTES: u64 = 64 << 20;

/// Slots for `copies` copies of a style of `points` strand points: as many as `max_bytes`
/// holds and a texel buffer of `max_elements` words can index, at least one.
pub fn slots_for(points: usize, copies: usize, max_bytes: u64, max_elements: u64) -> usize {
    let points = points.max(1) as u64;
    let fit = (max_bytes / (points * BYTES_PER_POINT)).min(max_elements / points);
    fit.clamp(1, copies.max(1) as u64) as usize
}

/// What one rasterized copy does with the cache this frame (rasterize.comp's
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

/// What a rasterized copy draws whose light its slot holds: the light's inputs (`key`), the
/// strands drawn (a prefix) and the segments per chord, which decide which vertices are drawn.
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

/// `VertexLightCache::plan` for slots that hold `filled`.
fn plan_slots(filled: &[Option<VertexLightDraw>], draws: &[VertexLightDraw], redrawn: bool) -> Vec<LightCache> {
    draws
        .iter()
        .enumerate()
        .map(|(slot, draw)| match filled.get(slot) {
            None => LightCache::Off,
            Some(Some(held)) if !redrawn && held.key == draw.key && held.segments_per_chord == draw.segments_per_chord && draw.strands <= held.strands => LightCache::Read,
            Some(_) => LightCache::Store,
        })
        .collect()
}

pub struct VertexLightCache {
    /// One word per strand point and slot.
    pub buffer: Buffer,
    /// Words per slot: the style's strand points.
    slot_points: u32,
    /// What each slot holds, the rasterized copies in order (`None`: nothing, or a frame that
    /// stored it has not run).
    filled: Vec<Option<VertexLightDraw>>,
}

/// The cache's slots and bytes on `ctx` for a style of `points` strand points drawn as
/// `copies` copies (render/limits.rs counts them before anything is allocated).
pub fn size_on(ctx: &GpuContext, points: usize, copies: usize) -> (usize, u64) {
    let slots = slots_for(points, copies, MAX_BYTES, u64::from(ctx.properties.limits.max_texel_buffer_elements));
    (slots, (points.max(1) * slots) as u64 * BYTES_PER_POINT)
}

impl VertexLightCache {
    /// A cache for a style of `points` strand points drawn as `copies` copies.
    pub fn new(ctx: &GpuContext, points: usize, copies: usize) -> Result<VertexLightCache> {
        let (slots, bytes) = size_on(ctx, points, copies);
        let buffer = Buffer::new(ctx, "vertex light", bytes, vk::BufferUsageFlags::STORAGE_TEXEL_BUFFER, MemoryLocation::GpuOnly)?
            .with_texel_view(ctx, vk::Format::R32_UINT)?;
        Ok(VertexLightCache { buffer, slot_points: points.max(1) as u32, filled: vec![None; slots] })
    }

    /// Words per slot (rasterize.comp's `light_slot_points`).
    pub fn slot_points(&self) -> u32 {
        self.slot_points
    }

    /// What this frame's rasterized copies do with the cache to draw `draws` (one per copy, in
    /// order; empty: a frame that lights every vertex): each copy with a slot reads it where it
    /// holds the vertices that copy draws under the same light and this frame redraws nothing
    /// the light reads (`redrawn`: the shadow map, the volume or its lighting), else stores
    /// them; the copies past the slots light theirs.
    pub fn plan(&self, draws: &[VertexLightDraw], redrawn: bool) -> Vec<LightCache> {
        plan_slots(&self.filled, draws, redrawn)
    }

    /// Forget what the slots hold (before recording a frame that may write them).
    pub fn forget(&mut self) -> Vec<Option<VertexLightDraw>> {
        let slots = self.filled.len();
        std::mem::replace(&mut self.filled, vec![None; slots])
    }

    /// Record what each slot holds once a frame has run: what it stored (`Store`), or what it
    /// held before (`held`, from `forget`) where the copy read it.
    pub fn set_filled(&mut self, draws: &[VertexLightDraw], modes: &[LightCache], held: Vec<Option<VertexLightDraw>>) {
        for (slot, held) in held.into_iter().enumerate() {
            self.filled[slot] = match (modes.get(slot), draws.get(slot)) {
                (Some(LightCache::Store), Some(draw)) => Some(*draw),
                (Some(LightCache::Read), _) => held,
                _ => None,
            };
        }
    }

    pub fn memory(&self) -> (&'static str, u64) {
        ("vertex_light", self.buffer.size)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn draw(x: f32, strands: u32, segments_per_chord: u32) -> VertexLightDraw {
        VertexLightDraw { key: VertexLightKey::new(&bytemuck::Zeroable::zeroed(), [x, 0.0, 0.0]), strands, segments_per_chord }
    }

    #[test]
    fn slots_fit_the_budget_and_the_texel_buffer_and_one_copy_always_has_one() {
        // The curly style's 800,000 points: 20 slots in 64 MiB, 16 copies take 16.
        assert_eq!(slots_for(800_000, 16, MAX_BYTES, u64::MAX), 16);
        assert_eq!(slots_for(394_640, 64, MAX_BYTES, u64::MAX), 42);
        assert_eq!(slots_for(394_640, 64, MAX_BYTES, 4 * 394_640 + 5), 4);
        // A style past the budget still caches its first copy; no copies, one slot.
        assert_eq!(slots_for(100_000_000, 3, MAX_BYTES, u64::MAX), 1);
        assert_eq!(slots_for(10, 0, MAX_BYTES, u64::MAX), 1);
    }

    #[test]
    fn each_copy_reads_its_own_slot_while_its_draw_and_light_stay() {
        let held = [Some(draw(0.0, 100, 1)), Some(draw(2.0, 50, 2)), None];
        let same = [draw(0.0, 100, 1), draw(2.0, 40, 2), draw(4.0, 10, 1)];
        assert_eq!(plan_slots(&held, &same, false), [LightCache::Read, LightCache::Read, LightCache::Store]);
        // Anything the light reads redrawn: every slot stores.
        assert_eq!(plan_slots(&held, &same, true), [LightCache::Store; 3]);
        // A copy that moved, draws more strands or other chords stores; the others read.
        let changed = [draw(1.0, 100, 1), draw(2.0, 51, 2)];
        assert_eq!(plan_slots(&held, &changed, false), [LightCache::Store, LightCache::Store]);
        let chords = [draw(0.0, 100, 2), draw(2.0, 50, 2)];
        assert_eq!(plan_slots(&held, &chords, false), [LightCache::Store, LightCache::Read]);
        // Copies past the slots light their own vertices.
        assert_eq!(plan_slots(&held[..1], &same, false), [LightCache::Read, LightCache::Off, LightCache::Off]);
    }
}
