//! SPIR-V compiled by build.rs from `shaders/`, embedded in the binary.

use super::GpuContext;
use anyhow::{anyhow, Result};
use ash::vk;

include!(concat!(env!("OUT_DIR"), "/shaders.rs"));

/// The embedded SPIR-V of `path` (relative to shaders/, e.g. "strands/strands.vert").
pub fn embedded(path: &str) -> Result<Vec<u32>> {
    let bytes = EMBEDDED
        .iter()
        .find(|(p, _)| *p == path)
        .map(|(_, b)| *b)
        .ok_or_else(|| anyhow!("no embedded shader {path}"))?;
    Ok(ash::util::read_spv(&mut std::io::Cursor::new(bytes))?)
}

pub fn create_module(ctx: &GpuContext, path: &str) -> Result<vk::ShaderModule> {
    let words = embedded(path)?;
    Ok(unsafe { ctx.device.create_shader_module(&vk::ShaderModuleCreateInfo::default().code(&words), None)? })
}
