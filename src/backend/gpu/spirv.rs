//! The step as SPIR-V for Vulkan adapters, compiled here with naga (the compiler inside wgpu) so that
//! it is valid SPIR-V. naga decorates every array type with `ArrayStride` and every struct member with
//! `Offset`, also the types of function-scope variables (the step's `array<i32, 335>` of a robot's
//! values and the like), which SPIR-V 1.4 and later forbid there (the Khronos validation layer's
//! `VUID-StandaloneSpirv-None-10684`; naga's open issue gfx-rs/wgpu#7696), and NVIDIA's driver has been
//! seen to crash on in `vkCreateComputePipelines`. [`without_function_layouts`] removes those
//! decorations where only function-scope (or private or workgroup) variables use the type; a type that
//! an interface (uniform or storage buffer) also uses must keep its layout, and the shaders avoid that
//! case (a struct copied out of a buffer is indexed only by constants, and what is indexed at run time
//! is made a vector first: shaders/layout.wgsl `goals_x`): [`misplaced_layouts`] finds any left, and
//! the step refuses to build with one.

use anyhow::{anyhow, bail, Result};

/// SPIR-V opcodes and enumerants read here (the SPIR-V specification's numbers).
const OP_DECORATE: u32 = 71;
const OP_MEMBER_DECORATE: u32 = 72;
const OP_TYPE_ARRAY: u32 = 28;
const OP_TYPE_RUNTIME_ARRAY: u32 = 29;
const OP_TYPE_STRUCT: u32 = 30;
const OP_TYPE_POINTER: u32 = 32;
const DECORATION_ARRAY_STRIDE: u32 = 6;
const DECORATION_MATRIX_STRIDE: u32 = 7;
const DECORATION_OFFSET: u32 = 35;
/// Storage classes whose variables' types must not carry an explicit layout (Private, Function,
/// Workgroup without the explicit-layout capability, which the step does not declare).
const LAYOUT_FREE: [u32; 3] = [6, 7, 4];
/// Storage classes whose types must carry one (Uniform, StorageBuffer, PushConstant).
const LAID_OUT: [u32; 3] = [2, 12, 9];

/// The step's WGSL as a SPIR-V module with every entry point, validated by naga as wgpu would, with
/// the function-scope types' layouts removed. SPIR-V 1.3 (what Vulkan 1.1 takes); index and buffer
/// accesses clamped into range (as wgpu does where a device lacks robust buffer access) and loops
/// bounded, so that this module, which no wgpu check sees, can read or write nothing outside its
/// bindings and cannot hang the device.
pub fn step_spirv(source: &str) -> Result<Vec<u32>> {
    let module = naga::front::wgsl::parse_str(source)
        .map_err(|e| anyhow!("the step does not parse: {}", e.emit_to_string(source)))?;
    let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::default())
        .validate(&module)
        .map_err(|e| anyhow!("the step does not validate: {}", e.emit_to_string(source)))?;
    use naga::proc::BoundsCheckPolicy::{Restrict, Unchecked};
    let options = naga::back::spv::Options {
        lang_version: (1, 3),
        flags: naga::back::spv::WriterFlags::empty(),
        bounds_check_policies: naga::proc::BoundsCheckPolicies {
            index: Restrict,
            buffer: Restrict,
            image_load: Unchecked,
            binding_array: Unchecked,
        },
        force_loop_bounding: true,
        ..Default::default()
    };
    let words = naga::back::spv::write_vec(&module, &info, &options, None)
        .map_err(|e| anyhow!("naga cannot write the step as SPIR-V: {e}"))?;
    let words = without_function_layouts(&words)?;
    let left = misplaced_layouts(&words)?;
    if !left.is_empty() {
        bail!("the step's SPIR-V has function-scope types that buffers use too (ids {left:?}): their layout cannot be removed");
    }
    Ok(words)
}

/// One instruction: its opcode and its operands (the words after the first).
fn instructions(words: &[u32]) -> Result<Vec<(u32, &[u32])>> {
    if words.len() < 5 || words[0] != 0x0723_0203 {
        bail!("not a SPIR-V module");
    }
    let mut out = Vec::new();
    let mut at = 5;
    while at < words.len() {
        let count = (words[at] >> 16) as usize;
        if count == 0 || at + count > words.len() {
            bail!("a malformed SPIR-V instruction at word {at}");
        }
        out.push((words[at] & 0xffff, &words[at + 1..at + count]));
        at += count;
    }
    Ok(out)
}

/// Type ids reachable from pointers of the storage classes `classes` (the pointee, and the element
/// and member types within it).
fn reachable(insts: &[(u32, &[u32])], classes: &[u32]) -> std::collections::HashSet<u32> {
    let mut parts: std::collections::HashMap<u32, &[u32]> = Default::default();
    for &(op, ops) in insts {
        match op {
            OP_TYPE_ARRAY | OP_TYPE_RUNTIME_ARRAY => {
                parts.insert(ops[0], &ops[1..2]);
            }
            OP_TYPE_STRUCT => {
                parts.insert(ops[0], &ops[1..]);
            }
            _ => {}
        }
    }
    let mut seen = std::collections::HashSet::new();
    let mut todo: Vec<u32> = insts
        .iter()
        .filter(|(op, ops)| *op == OP_TYPE_POINTER && classes.contains(&ops[1]))
        .map(|(_, ops)| ops[2])
        .collect();
    while let Some(t) = todo.pop() {
        if seen.insert(t) {
            todo.extend(parts.get(&t).copied().unwrap_or_default());
        }
    }
    seen
}

/// Whether an instruction is an explicit-layout decoration, and of which type.
fn layout_target(op: u32, ops: &[u32]) -> Option<u32> {
    match op {
        OP_DECORATE if ops.get(1) == Some(&DECORATION_ARRAY_STRIDE) => Some(ops[0]),
        OP_MEMBER_DECORATE if matches!(ops.get(2), Some(&DECORATION_OFFSET | &DECORATION_MATRIX_STRIDE)) => {
            Some(ops[0])
        }
        _ => None,
    }
}

/// `words` without the explicit-layout decorations of the types that only layout-free variables
/// (function, private, workgroup) use. Nothing else changes: the decorations only say how a type is
/// laid out in memory that the shader shares with the outside, which such variables never are.
pub fn without_function_layouts(words: &[u32]) -> Result<Vec<u32>> {
    let insts = instructions(words)?;
    let free = reachable(&insts, &LAYOUT_FREE);
    let laid_out = reachable(&insts, &LAID_OUT);
    let mut out = words[..5].to_vec();
    for (op, ops) in insts {
        if layout_target(op, ops).is_some_and(|t| free.contains(&t) && !laid_out.contains(&t)) {
            continue;
        }
        out.push(((ops.len() as u32 + 1) << 16) | op);
        out.extend_from_slice(ops);
    }
    Ok(out)
}

/// The types that carry an explicit layout and that a layout-free variable uses (what the Khronos
/// validation layer reports as `VUID-StandaloneSpirv-None-10684`), sorted.
pub fn misplaced_layouts(words: &[u32]) -> Result<Vec<u32>> {
    let insts = instructions(words)?;
    let free = reachable(&insts, &LAYOUT_FREE);
    let mut ids: Vec<u32> =
        insts.iter().filter_map(|&(op, ops)| layout_target(op, ops)).filter(|t| free.contains(t)).collect();
    ids.sort();
    ids.dedup();
    Ok(ids)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::gpu::shader::{step_source, Shape};
    use crate::backend::gpu::{LookupMemory, SenseLayout};

    /// naga's own SPIR-V for the step (what wgpu gives a Vulkan driver).
    fn nagas(source: &str) -> Vec<u32> {
        let module = naga::front::wgsl::parse_str(source).unwrap();
        let info =
            naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::default())
                .validate(&module)
                .unwrap();
        let options = naga::back::spv::Options { lang_version: (1, 6), ..Default::default() };
        naga::back::spv::write_vec(&module, &info, &options, None).unwrap()
    }

    #[test]
    fn the_steps_spirv_has_no_layout_on_a_function_scope_type_in_any_layout_or_shape() {
        let mut cfg = crate::config::Config::default();
        for (team, rps) in [(1, 1), (3, 2), (5, 3), (8, 4)] {
            cfg.game.team_size = team;
            cfg.sense.rays_per_sector = rps;
            for lookups in [LookupMemory::Storage, LookupMemory::Uniform] {
                for sensing in [SenseLayout::Robot, SenseLayout::Sector] {
                    let source =
                        step_source(lookups, Shape::of(&cfg.step_params(), sensing, Default::default())).unwrap();
                    let what = format!("team {team}, {rps} rays a sector, {lookups:?}, {sensing:?}");
                    let raw = nagas(&source);
                    // naga's own has them (this test would pass without the removal otherwise) ...
                    assert!(!misplaced_layouts(&raw).unwrap().is_empty(), "{what}");
                    // ... ours none, and differs from it only by the removed decorations
                    let ours = step_spirv(&source).unwrap();
                    assert_eq!(misplaced_layouts(&ours).unwrap(), Vec::<u32>::new(), "{what}");
                    let stripped = without_function_layouts(&raw).unwrap();
                    let (a, b) = (instructions(&raw).unwrap(), instructions(&stripped).unwrap());
                    let mut kept = a.iter().filter(|(op, ops)| {
                        layout_target(*op, ops).is_none() || b.iter().any(|(o, x)| o == op && x == ops)
                    });
                    assert!(b.iter().all(|i| kept.next() == Some(i)), "{what}: more than decorations changed");
                    assert!(b.len() < a.len(), "{what}");
                }
            }
        }
    }

    /// A module header and instructions: (opcode, operands).
    fn module(insts: &[(u32, &[u32])]) -> Vec<u32> {
        let mut w = vec![0x0723_0203, 0x0001_0300, 0, 100, 0];
        for (op, ops) in insts {
            w.push(((ops.len() as u32 + 1) << 16) | op);
            w.extend_from_slice(ops);
        }
        w
    }

    #[test]
    fn a_type_that_a_buffer_uses_too_keeps_its_layout_and_is_reported() {
        // %1 int, %2 = array of %1 (stride 4) used by a Function pointer %3 and a StorageBuffer struct
        // %4 (member offset 0) through pointer %5; %6 = array %1 (stride 4) only in a Function pointer %7
        let words = module(&[
            (OP_DECORATE, &[2, DECORATION_ARRAY_STRIDE, 4]),
            (OP_DECORATE, &[6, DECORATION_ARRAY_STRIDE, 4]),
            (OP_MEMBER_DECORATE, &[4, 0, DECORATION_OFFSET, 0]),
            (21, &[1, 32, 1]),
            (OP_TYPE_ARRAY, &[2, 1, 9]),
            (OP_TYPE_POINTER, &[3, 7, 2]),
            (OP_TYPE_STRUCT, &[4, 2]),
            (OP_TYPE_POINTER, &[5, 12, 4]),
            (OP_TYPE_ARRAY, &[6, 1, 9]),
            (OP_TYPE_POINTER, &[7, 7, 6]),
        ]);
        assert_eq!(misplaced_layouts(&words).unwrap(), [2, 6]);
        let out = without_function_layouts(&words).unwrap();
        // %6's stride went, %2's and the struct's offset stayed, and %2 is still reported
        assert_eq!(misplaced_layouts(&out).unwrap(), [2]);
        assert_eq!(out.len(), words.len() - 4);
        assert!(instructions(&out).unwrap().iter().any(|&(op, ops)| op == OP_MEMBER_DECORATE && ops[0] == 4));
    }

    #[test]
    fn malformed_spirv_is_an_error() {
        assert!(instructions(&[1, 2, 3]).is_err());
        let mut w = module(&[(OP_DECORATE, &[2, DECORATION_ARRAY_STRIDE, 4])]);
        w[5] = (9 << 16) | OP_DECORATE; // a word count past the end
        assert!(without_function_layouts(&w).is_err());
        w[5] = OP_DECORATE; // a word count of 0
        assert!(misplaced_layouts(&w).is_err());
    }
}
