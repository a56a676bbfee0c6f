//! The rules that turn `shaders/` into SPIR-V, shared by build.rs (which includes this file
//! with `#[path]`) and the run-time hot reload (`gpu::shaders::reload_from`). Depends on
//! nothing but std, shaderc and `shader_interface`, so that it compiles in both places.

use std::fs;
use std::path::{Path, PathBuf};

/// The include that carries the numbers shared with Rust, generated from
/// `src/shader_interface.rs` (no file on disk; build and hot reload serve the same text).
pub const INTERFACE_INCLUDE: &str = "interface.glsl";

/// File extensions that are shader stages, with their kind. Other files (`.glsl`) are includes.
pub const STAGES: &[(&str, shaderc::ShaderKind)] = &[
    ("vert", shaderc::ShaderKind::Vertex),
    ("frag", shaderc::ShaderKind::Fragment),
    ("comp", shaderc::ShaderKind::Compute),
    ("geom", shaderc::ShaderKind::Geometry),
];

/// One compiled stage.
pub struct Compiled {
    /// Path relative to the shader root, with '/' separators (e.g. "strands/strands.vert").
    pub rel: String,
    /// The source file.
    pub path: PathBuf,
    pub spirv: Vec<u8>,
    /// shaderc's warnings, if any.
    pub warnings: String,
}

/// Every file under `dir`, recursively, sorted.
pub fn collect(dir: &Path) -> Result<Vec<PathBuf>, String> {
    fn walk(dir: &Path, into: &mut Vec<PathBuf>) -> Result<(), String> {
        let entries = fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        for entry in entries {
            let path = entry.map_err(|e| format!("{}: {e}", dir.display()))?.path();
            if path.is_dir() {
                walk(&path, into)?;
            } else {
                into.push(path);
            }
        }
        Ok(())
    }
    let mut files = Vec::new();
    walk(dir, &mut files)?;
    files.sort();
    Ok(files)
}

/// The stage kind of a file, from its extension; None for includes and other files.
pub fn stage_of(path: &Path) -> Option<shaderc::ShaderKind> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    STAGES.iter().find(|(e, _)| *e == ext).map(|&(_, kind)| kind)
}

/// Options: Vulkan 1.3, optimised, with `#include "common/x.glsl"` resolved against `root`
/// (or the including file's folder); `"interface.glsl"` is generated.
pub fn compile_options(root: &Path) -> shaderc::CompileOptions<'static> {
    let root = root.to_path_buf();
    let mut options = shaderc::CompileOptions::new().expect("shaderc: no compile options");
    options.set_target_env(shaderc::TargetEnv::Vulkan, shaderc::EnvVersion::Vulkan1_3 as u32);
    options.set_optimization_level(shaderc::OptimizationLevel::Performance);
    options.set_generate_debug_info();
    options.set_include_callback(move |name, _kind, includer, _depth| {
        if name == INTERFACE_INCLUDE {
            return Ok(shaderc::ResolvedInclude {
                resolved_name: INTERFACE_INCLUDE.to_string(),
                content: crate::shader_interface::glsl_header(),
            });
        }
        let beside = Path::new(includer).parent().map(|p| p.join(name));
        let candidates = [root.join(name), beside.unwrap_or_default()];
        let candidate = candidates.iter().find(|c| c.is_file()).ok_or_else(|| format!("cannot find include {name}"))?;
        let content = fs::read_to_string(candidate).map_err(|e| e.to_string())?;
        Ok(shaderc::ResolvedInclude { resolved_name: candidate.display().to_string(), content })
    });
    options
}

/// Compile every stage under `root`. The input name shaderc reports errors under is
/// `{prefix}{rel}` (build.rs passes "shaders/"). Returns the stages, or every error message
/// (each shaderc error already starts with `file:line: error:`).
pub fn compile_dir(root: &Path, prefix: &str) -> Result<Vec<Compiled>, Vec<String>> {
    let files = collect(root).map_err(|e| vec![e])?;
    let compiler = shaderc::Compiler::new().map_err(|e| vec![format!("shaderc: no compiler: {e:?}")])?;
    let mut compiled = Vec::new();
    let mut errors = Vec::new();
    for path in files {
        let Some(kind) = stage_of(&path) else { continue };
        let rel = path.strip_prefix(root).unwrap_or(&path).to_string_lossy().replace('\\', "/");
        let source = match fs::read_to_string(&path) {
            Ok(s) => s,
            Err(e) => {
                errors.push(format!("{prefix}{rel}: {e}"));
                continue;
            }
        };
        let options = compile_options(root);
        match compiler.compile_into_spirv(&source, kind, &format!("{prefix}{rel}"), "main", Some(&options)) {
            Ok(artifact) => {
                let warnings =
                    if artifact.get_num_warnings() > 0 { artifact.get_warning_messages() } else { String::new() };
                compiled.push(Compiled { rel, path, spirv: artifact.as_binary_u8().to_vec(), warnings });
            }
            Err(err) => errors.push(err.to_string()),
        }
    }
    if errors.is_empty() {
        Ok(compiled)
    } else {
        Err(errors)
    }
}
