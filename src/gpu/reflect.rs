//! What a SPIR-V module declares: its stage, its descriptor bindings (set, binding, type,
//! count) and a compute shader's workgroup size. Descriptor set layouts and dispatch sizes
//! are built from this, so Rust cannot drift from GLSL.
//!
//! Hand-written because the reflection crates read only `LocalSize`, while shaderc emits
//! `LocalSizeId` for Vulkan 1.3; only the handful of instructions below are needed.

use anyhow::{bail, Result};
use ash::vk;
use std::collections::HashMap;

/// One descriptor a shader declares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReflectedBinding {
    pub set: u32,
    pub binding: u32,
    pub kind: vk::DescriptorType,
    pub count: u32,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Reflection {
    pub stage: vk::ShaderStageFlags,
    pub bindings: Vec<ReflectedBinding>,
    /// Workgroup size of a compute shader.
    pub local_size: Option<[u32; 3]>,
}

mod op {
    pub const ENTRY_POINT: u32 = 15;
    pub const EXECUTION_MODE: u32 = 16;
    pub const TYPE_IMAGE: u32 = 25;
    pub const TYPE_SAMPLER: u32 = 26;
    pub const TYPE_SAMPLED_IMAGE: u32 = 27;
    pub const TYPE_ARRAY: u32 = 28;
    pub const TYPE_RUNTIME_ARRAY: u32 = 29;
    pub const TYPE_STRUCT: u32 = 30;
    pub const TYPE_POINTER: u32 = 32;
    pub const CONSTANT: u32 = 43;
    pub const VARIABLE: u32 = 59;
    pub const DECORATE: u32 = 71;
    pub const EXECUTION_MODE_ID: u32 = 331;
}

const DECORATION_BLOCK: u32 = 2;
const DECORATION_BUFFER_BLOCK: u32 = 3;
const DECORATION_BINDING: u32 = 33;
const DECORATION_DESCRIPTOR_SET: u32 = 34;
const MODE_LOCAL_SIZE: u32 = 17;
const MODE_LOCAL_SIZE_ID: u32 = 38;
const STORAGE_UNIFORM_CONSTANT: u32 = 0;
const STORAGE_UNIFORM: u32 = 2;
const STORAGE_STORAGE_BUFFER: u32 = 12;
const DIM_BUFFER: u32 = 5;
const DIM_SUBPASS_DATA: u32 = 6;

#[derive(Clone, Copy)]
enum Type {
    Image { dim: u32, sampled: u32 },
    Sampler,
    SampledImage,
    Array { element: u32, length: u32 },
    RuntimeArray { element: u32 },
    Struct,
    Pointer { pointee: u32 },
}

/// Reflect `words` (a whole SPIR-V module with one entry point).
pub fn reflect(words: &[u32]) -> Result<Reflection> {
    if words.len() < 5 || words[0] != 0x0723_0203 {
        bail!("not a SPIR-V module");
    }
    let mut types: HashMap<u32, Type> = HashMap::new();
    let mut constants: HashMap<u32, u32> = HashMap::new();
    let mut sets: HashMap<u32, u32> = HashMap::new();
    let mut binding_of: HashMap<u32, u32> = HashMap::new();
    let mut blocks: HashMap<u32, u32> = HashMap::new();
    let mut variables: Vec<(u32, u32, u32)> = Vec::new(); // (id, pointer type, storage class)
    let mut stage = vk::ShaderStageFlags::empty();
    let mut local_size = None;
    let mut local_size_ids = None;
    let mut at = 5;
    while at < words.len() {
        let count = (words[at] >> 16) as usize;
        let opcode = words[at] & 0xffff;
        if count == 0 || at + count > words.len() {
            bail!("truncated SPIR-V instruction at word {at}");
        }
        let args = &words[at + 1..at + count];
        let arg = |i: usize| args.get(i).copied().unwrap_or(0);
        match opcode {
            op::ENTRY_POINT => {
                stage = match arg(0) {
                    0 => vk::ShaderStageFlags::VERTEX,
                    3 => vk::ShaderStageFlags::GEOMETRY,
                    4 => vk::ShaderStageFlags::FRAGMENT,
                    5 => vk::ShaderStageFlags::COMPUTE,
                    model => bail!("unsupported execution model {model}"),
                }
            }
            op::EXECUTION_MODE if arg(1) == MODE_LOCAL_SIZE => local_size = Some([arg(2), arg(3), arg(4)]),
            op::EXECUTION_MODE_ID if arg(1) == MODE_LOCAL_SIZE_ID => local_size_ids = Some([arg(2), arg(3), arg(4)]),
            op::TYPE_IMAGE => {
                types.insert(arg(0), Type::Image { dim: arg(2), sampled: arg(6) });
            }
            op::TYPE_SAMPLER => {
                types.insert(arg(0), Type::Sampler);
            }
            op::TYPE_SAMPLED_IMAGE => {
                types.insert(arg(0), Type::SampledImage);
            }
            op::TYPE_ARRAY => {
                types.insert(arg(0), Type::Array { element: arg(1), length: arg(2) });
            }
            op::TYPE_RUNTIME_ARRAY => {
                types.insert(arg(0), Type::RuntimeArray { element: arg(1) });
            }
            op::TYPE_STRUCT => {
                types.insert(arg(0), Type::Struct);
            }
            op::TYPE_POINTER => {
                types.insert(arg(0), Type::Pointer { pointee: arg(2) });
            }
            op::CONSTANT => {
                constants.insert(arg(1), arg(2));
            }
            op::VARIABLE => variables.push((arg(1), arg(0), arg(2))),
            op::DECORATE => match arg(1) {
                DECORATION_DESCRIPTOR_SET => {
                    sets.insert(arg(0), arg(2));
                }
                DECORATION_BINDING => {
                    binding_of.insert(arg(0), arg(2));
                }
                d @ (DECORATION_BLOCK | DECORATION_BUFFER_BLOCK) => {
                    blocks.insert(arg(0), d);
                }
                _ => {}
            },
            _ => {}
        }
        at += count;
    }
    if let Some(ids) = local_size_ids {
        let mut size = [1; 3];
        for (slot, id) in size.iter_mut().zip(ids) {
            *slot = *constants.get(&id).ok_or_else(|| anyhow::anyhow!("LocalSizeId names a non-constant id {id}"))?;
        }
        local_size = Some(size);
    }
    let mut bindings = Vec::new();
    for (id, pointer, class) in variables {
        let (Some(&set), Some(&binding)) = (sets.get(&id), binding_of.get(&id)) else { continue };
        let Some(&Type::Pointer { pointee, .. }) = types.get(&pointer) else { bail!("variable {id} is not a pointer") };
        let (mut ty, mut inner, mut count) = (types.get(&pointee).copied(), pointee, 1);
        if let Some(Type::Array { element, length }) = ty {
            count = *constants.get(&length).unwrap_or(&1);
            inner = element;
            ty = types.get(&element).copied();
        } else if let Some(Type::RuntimeArray { element }) = ty {
            count = 0;
            inner = element;
            ty = types.get(&element).copied();
        }
        let kind = match (class, ty) {
            (STORAGE_UNIFORM_CONSTANT, Some(Type::SampledImage)) => vk::DescriptorType::COMBINED_IMAGE_SAMPLER,
            (STORAGE_UNIFORM_CONSTANT, Some(Type::Sampler)) => vk::DescriptorType::SAMPLER,
            (STORAGE_UNIFORM_CONSTANT, Some(Type::Image { dim, sampled })) => match (dim, sampled) {
                (DIM_SUBPASS_DATA, _) => vk::DescriptorType::INPUT_ATTACHMENT,
                (DIM_BUFFER, 2) => vk::DescriptorType::STORAGE_TEXEL_BUFFER,
                (DIM_BUFFER, _) => vk::DescriptorType::UNIFORM_TEXEL_BUFFER,
                (_, 2) => vk::DescriptorType::STORAGE_IMAGE,
                _ => vk::DescriptorType::SAMPLED_IMAGE,
            },
            (STORAGE_UNIFORM, Some(Type::Struct)) if blocks.get(&inner) == Some(&DECORATION_BUFFER_BLOCK) => {
                vk::DescriptorType::STORAGE_BUFFER
            }
            (STORAGE_UNIFORM, Some(Type::Struct)) => vk::DescriptorType::UNIFORM_BUFFER,
            (STORAGE_STORAGE_BUFFER, Some(Type::Struct)) => vk::DescriptorType::STORAGE_BUFFER,
            _ => bail!("binding {set}.{binding} has a resource type this renderer does not use"),
        };
        bindings.push(ReflectedBinding { set, binding, kind, count });
    }
    bindings.sort_by_key(|b| (b.set, b.binding));
    if stage.is_empty() {
        bail!("the module has no entry point");
    }
    Ok(Reflection { stage, bindings, local_size })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn module(body: &[u32]) -> Vec<u32> {
        let mut words = vec![0x0723_0203, 0x0001_0600, 0, 100, 0];
        words.extend_from_slice(body);
        words
    }

    fn inst(opcode: u32, args: &[u32]) -> Vec<u32> {
        let mut v = vec![((args.len() as u32 + 1) << 16) | opcode];
        v.extend_from_slice(args);
        v
    }

    #[test]
    fn reads_bindings_kinds_and_local_size_id() {
        let mut body = Vec::new();
        body.extend(inst(op::ENTRY_POINT, &[5, 1, 0x6e69_616d, 0]));
        body.extend(inst(op::EXECUTION_MODE_ID, &[1, MODE_LOCAL_SIZE_ID, 10, 11, 12]));
        body.extend(inst(op::DECORATE, &[20, DECORATION_DESCRIPTOR_SET, 0]));
        body.extend(inst(op::DECORATE, &[20, DECORATION_BINDING, 7]));
        body.extend(inst(op::DECORATE, &[30, DECORATION_BLOCK]));
        body.extend(inst(op::DECORATE, &[21, DECORATION_DESCRIPTOR_SET, 0]));
        body.extend(inst(op::DECORATE, &[21, DECORATION_BINDING, 2]));
        body.extend(inst(op::CONSTANT, &[9, 10, 8]));
        body.extend(inst(op::CONSTANT, &[9, 11, 4]));
        body.extend(inst(op::CONSTANT, &[9, 12, 1]));
        body.extend(inst(op::TYPE_STRUCT, &[30, 9]));
        body.extend(inst(op::TYPE_POINTER, &[31, STORAGE_STORAGE_BUFFER, 30]));
        body.extend(inst(op::TYPE_IMAGE, &[40, 9, 2, 0, 0, 0, 2, 33]));
        body.extend(inst(op::TYPE_POINTER, &[41, STORAGE_UNIFORM_CONSTANT, 40]));
        body.extend(inst(op::VARIABLE, &[31, 20, STORAGE_STORAGE_BUFFER]));
        body.extend(inst(op::VARIABLE, &[41, 21, STORAGE_UNIFORM_CONSTANT]));
        let r = reflect(&module(&body)).unwrap();
        assert_eq!(r.stage, vk::ShaderStageFlags::COMPUTE);
        assert_eq!(r.local_size, Some([8, 4, 1]));
        assert_eq!(
            r.bindings,
            vec![
                ReflectedBinding { set: 0, binding: 2, kind: vk::DescriptorType::STORAGE_IMAGE, count: 1 },
                ReflectedBinding { set: 0, binding: 7, kind: vk::DescriptorType::STORAGE_BUFFER, count: 1 },
            ]
        );
    }

    /// Every binding in the GLSL is named from the generated interface, never a bare number.
    #[test]
    fn shaders_name_their_bindings() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
        for path in crate::gpu::shader_compiler::collect(&root).unwrap() {
            let text = std::fs::read_to_string(&path).unwrap();
            for (n, line) in text.lines().enumerate() {
                let bare = line.split("binding =").nth(1).map(|rest| rest.trim_start().starts_with(|c: char| c.is_ascii_digit()));
                assert_ne!(bare, Some(true), "{}:{}: a bare binding number", path.display(), n + 1);
            }
        }
    }

    #[test]
    fn rejects_what_is_not_spirv() {
        assert!(reflect(&[1, 2, 3]).is_err());
        assert!(reflect(&module(&[0x0005_0000])).is_err());
    }

    #[test]
    fn every_embedded_shader_reflects() {
        for (path, _) in crate::gpu::shaders::EMBEDDED {
            let words = crate::gpu::shaders::embedded(path).unwrap();
            let r = reflect(&words).unwrap_or_else(|e| panic!("{path}: {e}"));
            assert_eq!(r.local_size.is_some(), path.ends_with(".comp"), "{path}");
            assert!(r.bindings.iter().all(|b| b.set == 0), "{path}: one descriptor set per pass");
            use crate::shader_interface::binding;
            let known: Vec<u32> = binding::ALL.iter().map(|(_, v)| *v).collect();
            for b in &r.bindings {
                assert!(known.contains(&b.binding), "{path}: binding {} is not one of shader_interface::binding", b.binding);
            }
        }
    }
}
