//! The Vulkan backend: context (instance, device, queue, allocator, validation), memory
//! objects, shader modules, the timestamp profiler. No technique lives here.

pub mod context;
pub mod memory;
pub mod profiler;
pub mod shader_compiler;
pub mod shaders;

pub use context::{ContextOptions, GpuContext, ValidationCounts};
pub use memory::{Buffer, Image};
pub use profiler::Profiler;
pub mod descriptors;
pub mod pipeline;
pub use descriptors::{binding, sequential, Binding, DescriptorSet};
pub use pipeline::Pipeline;
pub mod swapchain;
pub use swapchain::Swapchain;
