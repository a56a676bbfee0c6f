//! What a rendered frame reports: its passes' GPU times, pixel and fragment counts, the
//! volume's and the level of detail's figures, and optionally its pixels.

use serde::Serialize;

/// Linked-list figures of a delivered frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct PpllStats {
    /// Fragments the frame appended (over all tiles).
    pub fragments: u64,
    /// Nodes the largest tile reserved: its fragments and the compute rasterizer's unused
    /// chunk ends (`PPLL_CHUNK_NODES`). What the pool must hold.
    pub nodes: u64,
    /// Nodes the pool holds.
    pub capacity: u64,
    /// Reserved nodes that did not fit (always 0 in a delivered frame: it is rendered again).
    pub dropped: u64,
    /// Times the pool grew (since the renderer was made).
    pub grows: u32,
    pub shrinks: u32,
    /// Screen tiles the frame was rendered in (more than 1 when the device's largest pool
    /// cannot hold the whole view's fragments).
    pub tiles: u32,
    /// Fragments per pixel the resolve sorted exactly: `k_buffer`, or where the strand level of
    /// detail draws a share r of the strands (and the list holds only strands) `k_buffer` × r,
    /// a power of two, at least 8 (render/resolve.rs, `k_for`, `MIN_LOD_K`).
    pub k_buffer: u32,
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
    /// The volume was voxelized this frame (the hair moved, or the grid, the strand subset or
    /// the voxelization changed); otherwise it is the last frame's.
    pub rebuilt: bool,
    /// Its lighting caches (light transmittance, AO) were recomputed this frame.
    pub relit: bool,
    /// The share of the style's strands it is built from: all (within `strand_ratio`) for
    /// still hair, the strand level of detail's weighted subset for moving hair.
    pub strand_ratio: f32,
    /// View pixels per ray along each axis (`raymarch_resolution`: 1, or 2 where any copy
    /// marched coarse); 0 when nothing was raymarched.
    pub raymarch_scale: u32,
    /// The raymarched copies that cast one ray per 2x2 pixels.
    pub coarse_copies: u32,
    /// Pixels across one voxel at the nearest raymarched copy's centre (`auto` chooses each
    /// copy's scale from its own: render/raymarch_scale.rs); 0 when nothing was raymarched.
    pub voxel_pixels: f32,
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
    /// Per style, the fraction of its strands drawn this frame (the strand level of detail's,
    /// within `strand_ratio`), and the mean layers per covered pixel all of them would make.
    pub strand_ratios: Vec<f32>,
    pub strand_layers: Vec<f32>,
    /// Per style, the segments its nearest rasterized copy draws as one chord (the compute
    /// rasterizer's segment level of detail; 1: every segment on its own).
    pub segments_per_chord: Vec<u32>,
    /// Per style, what its first rasterized copy did with the vertex light cache
    /// (render/vertex_light.rs): lit its vertices (`off`), lit and stored them, or read them.
    pub vertex_light: Vec<super::vertex_light::LightCache>,
    /// Per style, the same for each of its copies the compute rasterizer draws, in the order
    /// of their slots (empty where the frame lights every vertex).
    pub copy_vertex_light: Vec<Vec<super::vertex_light::LightCache>>,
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
