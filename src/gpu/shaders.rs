//! SPIR-V compiled by build.rs from `shaders/`, embedded in the binary, and the run-time
//! override table that hot reload (`reload_from`, R in the viewer) installs over it.

use super::device::Owned;
use super::reflect::{self, Reflection};
use super::shader_compiler;
use super::GpuContext;
use anyhow::{anyhow, Context as _, Result};
use ash::vk;
use std::collections::HashMap;
use std::path::Path;
use std::sync::RwLock;

include!(concat!(env!("OUT_DIR"), "/shaders.rs"));

/// Process-wide: SPIR-V from the last successful `reload_from`, consulted before EMBEDDED.
static OVERRIDES: RwLock<Option<HashMap<String, Vec<u32>>>> = RwLock::new(None);

/// At most this many error messages in a reload's error text.
const MAX_ERRORS: usize = 4;

/// The SPIR-V of `path` (relative to shaders/, e.g. "strands/strands.vert"): the reloaded
/// module if a reload installed one, else the embedded one.
pub fn embedded(path: &str) -> Result<Vec<u32>> {
    if let Some(table) = OVERRIDES.read().unwrap_or_else(|e| e.into_inner()).as_ref() {
        if let Some(words) = table.get(path) {
            return Ok(words.clone());
        }
    }
    let bytes = EMBEDDED
        .iter()
        .find(|(p, _)| *p == path)
        .map(|(_, b)| *b)
        .ok_or_else(|| anyhow!("no embedded shader {path}"))?;
    Ok(ash::util::read_spv(&mut std::io::Cursor::new(bytes))?)
}

/// A shader stage's SPIR-V with what it declares (bindings, workgroup size).
#[derive(Clone, Debug)]
pub struct Shader {
    /// Relative to shaders/, e.g. "strands/strands.vert".
    pub path: String,
    pub words: Vec<u32>,
    pub reflection: Reflection,
}

impl Shader {
    /// The current SPIR-V of `path` (a hot-reloaded module if one is installed).
    pub fn load(path: &str) -> Result<Shader> {
        let words = embedded(path)?;
        let reflection = reflect::reflect(&words).with_context(|| format!("reflecting {path}"))?;
        Ok(Shader { path: path.to_string(), words, reflection })
    }

    /// A module for pipeline creation (it may be dropped once the pipeline exists).
    pub fn module(&self, ctx: &GpuContext) -> Result<Owned<vk::ShaderModule>> {
        let info = vk::ShaderModuleCreateInfo::default().code(&self.words);
        // SAFETY: `words` is a whole SPIR-V module compiled by shaderc (build or hot reload).
        Owned::create(&ctx.shared, &self.path, |d| unsafe { d.create_shader_module(&info, None) })
    }
}

/// Compile every shader stage under `dir` (a copy of `shaders/`) with the build's rules. Only
/// if all compile is the new table installed (pipelines created afterwards use it); returns
/// the number of stages. On any error the table stays as it was and the error text (shaderc's
/// `file:line: error: ...`, a few lines at most) comes back.
pub fn reload_from(dir: &Path) -> std::result::Result<usize, String> {
    let prefix = format!("{}/", dir.display());
    let compiled = shader_compiler::compile_dir(dir, &prefix).map_err(|errors| {
        let mut lines: Vec<String> = errors
            .iter()
            .flat_map(|e| e.lines().map(str::trim).filter(|l| !l.is_empty() && *l != "compilation error:").map(String::from).collect::<Vec<_>>())
            .collect();
        if lines.len() > MAX_ERRORS {
            let more = lines.len() - MAX_ERRORS;
            lines.truncate(MAX_ERRORS);
            lines.push(format!("... and {more} more"));
        }
        lines.join("\n")
    })?;
    if compiled.is_empty() {
        return Err(format!("{}: no shader stages found", dir.display()));
    }
    let mut table = HashMap::new();
    for stage in compiled {
        let words = ash::util::read_spv(&mut std::io::Cursor::new(&stage.spirv))
            .map_err(|e| format!("{}: bad SPIR-V: {e}", stage.rel))?;
        table.insert(stage.rel, words);
    }
    let count = table.len();
    *OVERRIDES.write().unwrap_or_else(|e| e.into_inner()) = Some(table);
    Ok(count)
}

/// The override table as it is now, to put back with `restore_overrides` when what was built
/// from a newer one fails (every stage compiled, but a pipeline did not).
pub struct OverrideSnapshot(Option<HashMap<String, Vec<u32>>>);

pub fn snapshot_overrides() -> OverrideSnapshot {
    OverrideSnapshot(OVERRIDES.read().unwrap_or_else(|e| e.into_inner()).clone())
}

pub fn restore_overrides(snapshot: OverrideSnapshot) {
    *OVERRIDES.write().unwrap_or_else(|e| e.into_inner()) = snapshot.0;
}

/// Back to the embedded SPIR-V only.
pub fn clear_overrides() {
    *OVERRIDES.write().unwrap_or_else(|e| e.into_inner()) = None;
}

/// Number of embedded stages.
pub fn embedded_count() -> usize {
    EMBEDDED.len()
}
