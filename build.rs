//! Compiles every shader under `shaders/` to SPIR-V with shaderc and generates a table
//! (`$OUT_DIR/shaders.rs`) of the embedded modules. A GLSL error fails the build and
//! shaderc's message already carries `file:line`.

use std::fs;
use std::path::{Path, PathBuf};

const STAGES: &[(&str, shaderc::ShaderKind)] = &[
    ("vert", shaderc::ShaderKind::Vertex),
    ("frag", shaderc::ShaderKind::Fragment),
    ("comp", shaderc::ShaderKind::Compute),
    ("geom", shaderc::ShaderKind::Geometry),
];

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let out = PathBuf::from(std::env::var("OUT_DIR").unwrap()).join("spirv");
    fs::create_dir_all(&out).unwrap();
    println!("cargo:rerun-if-changed=shaders");

    let mut sources = Vec::new();
    collect(&root, &mut sources);
    sources.sort();

    let compiler = shaderc::Compiler::new().expect("shaderc: no compiler");
    let mut table = String::from("/// (path relative to shaders/, SPIR-V words) for every shader stage.\n");
    table.push_str("pub static EMBEDDED: &[(&str, &[u8])] = &[\n");
    let mut failed = false;
    for path in &sources {
        println!("cargo:rerun-if-changed={}", path.display());
        let rel = path.strip_prefix(&root).unwrap().to_string_lossy().replace('\\', "/");
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        let Some(&(_, kind)) = STAGES.iter().find(|(e, _)| *e == ext) else { continue };
        let source = fs::read_to_string(path).unwrap();
        let options = compile_options(&root);
        match compiler.compile_into_spirv(&source, kind, &format!("shaders/{rel}"), "main", Some(&options)) {
            Ok(artifact) => {
                if artifact.get_num_warnings() > 0 {
                    println!("cargo:warning={}", artifact.get_warning_messages().replace('\n', " | "));
                }
                let spv = out.join(format!("{}.spv", rel.replace('/', "__")));
                fs::write(&spv, artifact.as_binary_u8()).unwrap();
                table.push_str(&format!("    ({rel:?}, include_bytes!({:?})),\n", spv.display().to_string()));
            }
            Err(err) => {
                eprintln!("{err}");
                failed = true;
            }
        }
    }
    table.push_str("];\n");
    if failed {
        eprintln!("error: shader compilation failed (see the file:line messages above)");
        std::process::exit(1);
    }
    fs::write(PathBuf::from(std::env::var("OUT_DIR").unwrap()).join("shaders.rs"), table).unwrap();
}

fn collect(dir: &Path, into: &mut Vec<PathBuf>) {
    for entry in fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            collect(&path, into);
        } else {
            into.push(path);
        }
    }
}

/// Options shared by the build and run-time hot reload: Vulkan 1.3, optimised, with
/// `#include "common/x.glsl"` resolved against shaders/ (or the including file's folder).
fn compile_options(root: &Path) -> shaderc::CompileOptions<'static> {
    let root = root.to_path_buf();
    let mut options = shaderc::CompileOptions::new().unwrap();
    options.set_target_env(shaderc::TargetEnv::Vulkan, shaderc::EnvVersion::Vulkan1_3 as u32);
    options.set_optimization_level(shaderc::OptimizationLevel::Performance);
    options.set_generate_debug_info();
    options.set_include_callback(move |name, _kind, includer, _depth| {
        let beside = Path::new(includer).parent().map(|p| p.join(name));
        let candidates = [root.join(name), beside.unwrap_or_default()];
        let candidate = candidates.iter().find(|c| c.is_file()).ok_or_else(|| format!("cannot find include {name}"))?;
        let content = fs::read_to_string(candidate).map_err(|e| e.to_string())?;
        Ok(shaderc::ResolvedInclude { resolved_name: candidate.display().to_string(), content })
    });
    options
}
