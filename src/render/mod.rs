//! Techniques and frame assembly. Each pass lives in its own file and states what it reads
//! and writes; `frame.rs` puts a frame together from them, following the pure frame plan of
//! `plan.rs`.
//!
//! - the renderer: `renderer` (what it owns, construction, the frame loop), `limits` (every
//!   resource checked against the device first), `rebuild` (resources that follow the
//!   settings), `frame` (recording one frame), `plan` (which passes run), `style` (per-style
//!   resources), `content` (what is drawn), `report` (what a frame reports);
//! - the frame graph: `graph` (barriers from declared uses, timestamps, submission);
//! - passes: `animate`, `shadow_map`, `volume` (voxelize, transmittance), `clear`, `ppll`
//!   (the pool and its clear), `meshes`, `occlusion` (occlusion culling's depth), `strands`,
//!   `raymarch`, `resolve`, `composite`, `readback`;
//! - their helpers: `camera`, `lod`, `uniforms`, `targets`, `geometry`, `draw`, `crossings`
//!   (strands crossed per unit length, for ADSM), `strand_lod` and `segment_lod` (the strands
//!   and segments a copy draws), `strand_walk` (which strand each rasterizer lane walks).

pub mod animate;
pub mod camera;
pub mod clear;
pub mod composite;
pub mod content;
pub mod crossings;
pub mod draw;
mod frame;
pub mod geometry;
pub mod graph;
pub mod limits;
pub mod lod;
pub mod meshes;
pub mod occlusion;
pub mod plan;
pub mod ppll;
pub mod raymarch;
pub mod raymarch_scale;
pub mod readback;
mod rebuild;
pub mod renderer;
pub mod report;
pub mod resolve;
pub mod screen_rect;
pub mod segment_lod;
pub mod shadow_map;
pub mod strand_lod;
pub mod strand_walk;
pub mod strands;
pub mod style;
pub mod targets;
pub mod uniforms;
mod upload;
pub mod vertex_light;
pub mod volume;

pub use content::{framing_sphere, PreparedStyle, SceneContent, StyleRef};
pub use graph::Submission;
pub use renderer::{drawn_line_width, Renderer};
pub use report::{FrameOutput, LodStats, PpllStats, VolumeStats};
pub use style::needs_volume;
