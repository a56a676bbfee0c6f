//! vkhr: real-time hybrid hair rendering on Vulkan (a port of Jansson et al., EGSR 2019).
//!
//! Data flows one way: file → [`hair::HairStyle`] → [`hair::PreparedHair`] → GPU buffers →
//! passes ([`render`]) → image.

#![deny(clippy::undocumented_unsafe_blocks)]

pub mod app;
pub mod bench;
pub mod cli;
pub mod gpu;
pub mod hair;
pub mod image_io;
pub mod input;
pub mod mesh;
pub mod metrics;
pub mod reference;
pub mod render;
pub mod scene;
pub mod scene_edit;
pub mod settings;
pub mod shader_interface;
pub mod shading;
pub mod soak;
pub mod stats;
pub mod viewer;
