//! The frame report written by `--stats PATH.json`.

use serde::Serialize;
use serde_json::{Map, Value};

#[derive(Clone, Debug, Serialize)]
pub struct LoadStats {
    pub dropped_strands: usize,
    pub notes: Vec<String>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Stats {
    pub device: String,
    pub input: String,
    pub renderer: String,
    pub strands: usize,
    pub segments: usize,
    /// Hair styles and meshes in the frame.
    pub styles: usize,
    pub meshes: usize,
    pub width: u32,
    pub height: u32,
    pub frames: u32,
    /// Camera distance in bounding-sphere radii.
    pub camera_distance: f32,
    /// GPU time of the last frame: the sum of its passes (each submitted on its own).
    pub frame_ms: f64,
    /// Pass name → GPU ms, in execution order.
    pub passes: Map<String, Value>,
    /// Resource → bytes of GPU memory.
    pub memory: Map<String, Value>,
    pub memory_total: u64,
    pub hair_pixels: u64,
    /// Linked-list figures (null when transparency is off).
    pub ppll: Option<crate::render::PpllStats>,
    /// Volume figures (null when no pass used the volume): resolution, bytes, samples per ray.
    pub volume: Option<crate::render::VolumeStats>,
    /// Hybrid level of detail: each instance's level and how many each path drew.
    pub lod: crate::render::LodStats,
    /// What the reference would allocate for its fixed pool at this size (32 nodes/pixel).
    pub reference_ppll_bytes: u64,
    pub validation_errors: u32,
    pub validation_warnings: u32,
    pub load: LoadStats,
    pub settings: Map<String, Value>,
}

pub fn ordered_ms(passes: &[(&'static str, f64)]) -> Map<String, Value> {
    passes.iter().map(|(name, ms)| (name.to_string(), Value::from(*ms))).collect()
}

pub fn ordered_bytes(memory: &[(&'static str, u64)]) -> Map<String, Value> {
    memory.iter().map(|(name, bytes)| (name.to_string(), Value::from(*bytes))).collect()
}
