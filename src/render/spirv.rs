//! Reading a compiled shader's interface from its SPIR-V words (SPIR-V
//! specification, section 3), for the tests that check the Rust side of
//! the shaders against what glslang compiled: a block's member offsets
//! (the push constants, the frame uniforms; see [`super::layout`]) and the
//! descriptors a shader declares (see [`super::bindings`]). Without debug
//! names: the optimiser strips those.

use std::collections::HashMap;

use ash::vk;

const OP_TYPE_IMAGE: u32 = 25;
const OP_TYPE_SAMPLED_IMAGE: u32 = 27;
const OP_TYPE_POINTER: u32 = 32;
const OP_VARIABLE: u32 = 59;
const OP_DECORATE: u32 = 71;
const OP_MEMBER_DECORATE: u32 = 72;
const DECORATION_BLOCK: u32 = 2;
const DECORATION_BUFFER_BLOCK: u32 = 3;
const DECORATION_BINDING: u32 = 33;
const DECORATION_DESCRIPTOR_SET: u32 = 34;
const DECORATION_OFFSET: u32 = 35;
const STORAGE_UNIFORM_CONSTANT: u32 = 0;
const STORAGE_UNIFORM: u32 = 2;
const STORAGE_PUSH_CONSTANT: u32 = 9;
const STORAGE_STORAGE_BUFFER: u32 = 12;

/// Each instruction of a module: its opcode and its words (the first
/// included), after the header; None when one runs past the end.
fn instructions(words: &[u32]) -> Option<Vec<(u32, &[u32])>> {
    let mut out = Vec::new();
    let mut i = 5; // after the header
    while i < words.len() {
        let count = (words[i] >> 16) as usize;
        let inst = words.get(i..i + count.max(1))?;
        out.push((words[i] & 0xffff, inst));
        i += count.max(1);
    }
    Some(out)
}

/// Where a block lives, to find it in SPIR-V without debug names (the
/// optimiser strips those).
#[derive(Clone, Copy, Debug)]
pub enum BlockKind {
    PushConstant,
    /// A uniform buffer at this binding.
    Uniform(u32),
}

/// Member offsets, in member order, of the block variable of `kind` in a
/// SPIR-V module: read from OpVariable, OpTypePointer, OpDecorate Binding and
/// OpMemberDecorate Offset (SPIR-V specification, section 3).
pub fn spirv_block_offsets(words: &[u32], kind: BlockKind) -> Option<Vec<u32>> {
    let mut pointers = HashMap::new(); // pointer id -> pointee
    let mut variables = Vec::new(); // (pointer type, id, storage class)
    let mut bindings = HashMap::new(); // id -> binding
    let mut offsets = Vec::new(); // (struct, member, offset)
    for (op, inst) in instructions(words)? {
        match (op, inst) {
            (OP_TYPE_POINTER, [_, id, _, pointee]) => {
                pointers.insert(*id, *pointee);
            }
            (OP_VARIABLE, [_, ty, id, storage, ..]) => variables.push((*ty, *id, *storage)),
            (OP_DECORATE, [_, id, DECORATION_BINDING, b]) => {
                bindings.insert(*id, *b);
            }
            (OP_MEMBER_DECORATE, [_, id, member, DECORATION_OFFSET, o]) => {
                offsets.push((*id, *member, *o))
            }
            _ => {}
        }
    }
    let (ty, _, _) = variables.into_iter().find(|(_, id, storage)| match kind {
        BlockKind::PushConstant => *storage == STORAGE_PUSH_CONSTANT,
        BlockKind::Uniform(b) => *storage == STORAGE_UNIFORM && bindings.get(id) == Some(&b),
    })?;
    let block = *pointers.get(&ty)?;
    let mut members: Vec<(u32, u32)> = offsets
        .into_iter()
        .filter(|(id, _, _)| *id == block)
        .map(|(_, m, o)| (m, o))
        .collect();
    members.sort();
    Some(members.into_iter().map(|(_, o)| o).collect())
}

/// The descriptors a module declares: (set, binding, type) of each
/// resource variable, in the order they are declared. Types: a uniform
/// block, a storage block (either storage class), a combined image sampler,
/// a storage image (an image that is not sampled).
pub fn spirv_descriptors(words: &[u32]) -> Vec<(u32, u32, vk::DescriptorType)> {
    let Some(instructions) = instructions(words) else {
        return Vec::new();
    };
    let mut pointers = HashMap::new(); // pointer id -> pointee
    let mut images = HashMap::new(); // image type id -> sampled (1) or storage (2)
    let mut sampled_images = Vec::new(); // sampled image type ids
    let mut decorations: HashMap<(u32, u32), u32> = HashMap::new(); // (id, decoration) -> value
    let mut variables = Vec::new(); // (pointer type, id, storage class)
    for &(op, inst) in &instructions {
        match (op, inst) {
            (OP_TYPE_POINTER, [_, id, _, pointee]) => {
                pointers.insert(*id, *pointee);
            }
            (OP_TYPE_IMAGE, [_, id, _, _, _, _, _, sampled, ..]) => {
                images.insert(*id, *sampled);
            }
            (OP_TYPE_SAMPLED_IMAGE, [_, id, _]) => sampled_images.push(*id),
            (OP_DECORATE, [_, id, decoration, value, ..]) => {
                decorations.insert((*id, *decoration), *value);
            }
            (OP_DECORATE, [_, id, decoration]) => {
                decorations.insert((*id, *decoration), 0);
            }
            (OP_VARIABLE, [_, ty, id, storage, ..]) => variables.push((*ty, *id, *storage)),
            _ => {}
        }
    }
    variables
        .into_iter()
        .filter_map(|(ty, id, storage)| {
            let set = *decorations.get(&(id, DECORATION_DESCRIPTOR_SET))?;
            let binding = *decorations.get(&(id, DECORATION_BINDING))?;
            let pointee = *pointers.get(&ty)?;
            let kind = match storage {
                STORAGE_UNIFORM if decorations.contains_key(&(pointee, DECORATION_BLOCK)) => {
                    vk::DescriptorType::UNIFORM_BUFFER
                }
                STORAGE_UNIFORM
                    if decorations.contains_key(&(pointee, DECORATION_BUFFER_BLOCK)) =>
                {
                    vk::DescriptorType::STORAGE_BUFFER
                }
                STORAGE_STORAGE_BUFFER => vk::DescriptorType::STORAGE_BUFFER,
                STORAGE_UNIFORM_CONSTANT if sampled_images.contains(&pointee) => {
                    vk::DescriptorType::COMBINED_IMAGE_SAMPLER
                }
                STORAGE_UNIFORM_CONSTANT if images.get(&pointee) == Some(&2) => {
                    vk::DescriptorType::STORAGE_IMAGE
                }
                _ => return None,
            };
            Some((set, binding, kind))
        })
        .collect()
}
