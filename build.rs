//! Compiles every shader under `shaders/` to SPIR-V with shaderc and generates a table
//! (`$OUT_DIR/shaders.rs`) of the embedded modules. A GLSL error fails the build and
//! shaderc's message already carries `file:line`. The rules live in
//! `src/gpu/shader_compiler.rs`, shared with the run-time hot reload (R in the viewer).

#[path = "src/gpu/shader_compiler.rs"]
#[allow(dead_code)]
mod shader_compiler;
#[path = "src/shader_interface.rs"]
#[allow(dead_code)]
mod shader_interface;

use std::fs;
use std::path::{Path, PathBuf};

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let out_dir = PathBuf::from(std::env::var("OUT_DIR").unwrap());
    let out = out_dir.join("spirv");
    fs::create_dir_all(&out).unwrap();
    println!("cargo:rerun-if-changed=shaders");
    println!("cargo:rerun-if-changed=src/gpu/shader_compiler.rs");
    println!("cargo:rerun-if-changed=src/shader_interface.rs");
    for path in shader_compiler::collect(&root).unwrap() {
        println!("cargo:rerun-if-changed={}", path.display());
    }

    let compiled = match shader_compiler::compile_dir(&root, "shaders/") {
        Ok(compiled) => compiled,
        Err(errors) => {
            for err in errors {
                eprintln!("{err}");
            }
            eprintln!("error: shader compilation failed (see the file:line messages above)");
            std::process::exit(1);
        }
    };
    let mut table = String::from("/// (path relative to shaders/, SPIR-V words) for every shader stage.\n");
    table.push_str("pub static EMBEDDED: &[(&str, &[u8])] = &[\n");
    for stage in &compiled {
        if !stage.warnings.is_empty() {
            println!("cargo:warning={}", stage.warnings.replace('\n', " | "));
        }
        let spv = out.join(format!("{}.spv", stage.rel.replace('/', "__")));
        fs::write(&spv, &stage.spirv).unwrap();
        table.push_str(&format!("    ({:?}, include_bytes!({:?})),\n", stage.rel, spv.display().to_string()));
    }
    table.push_str("];\n");
    fs::write(out_dir.join("shaders.rs"), table).unwrap();
}
