//! The Vulkan backend: context (instance, device, queue, allocator, validation), owned device
//! objects, memory objects, shader modules and their reflection, descriptor sets, pipelines,
//! the timestamp profiler and the swapchain. No technique lives here.

pub mod context;
pub mod descriptors;
pub mod device;
pub mod memory;
pub mod pipeline;
pub mod profiler;
pub mod reflect;
pub mod shader_compiler;
pub mod shaders;
pub mod swapchain;

pub use context::{ContextOptions, GpuContext, Submitter, ValidationCounts};
pub use descriptors::DescriptorSet;
pub use device::{CommandBuffer, Owned};
pub use memory::{Buffer, Image};
pub use pipeline::{Pipeline, PipelineLayout};
pub use profiler::Profiler;
pub use shaders::Shader;
pub use swapchain::Swapchain;
