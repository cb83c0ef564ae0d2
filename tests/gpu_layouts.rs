//! The GPU step in every layout against the CPU: the pinned games of `ctf gpu-check` and the
//! conformance suite's mixed batches, in both lookup layouts, both sensing layouts and (on Vulkan)
//! both ways of compiling the shader. Small enough to run on every implementation: CI runs this file
//! on lavapipe, SwiftShader and llvmpipe through OpenGL (.ci/run).

mod common;

use common::{conformance_of, gpu};
use ctf_evo::backend::cpu::CpuBackend;
use ctf_evo::backend::gpu::{GpuBackend, LookupMemory, SenseLayout, ShaderPath};

/// Every layout of the step on this adapter: both lookup and both sensing layouts, and on Vulkan
/// wgpu's own compilation of the WGSL too (in the default layout).
fn every_layout(g: &GpuBackend) -> Vec<GpuBackend> {
    let mut out = Vec::new();
    for m in [LookupMemory::Storage, LookupMemory::Uniform] {
        for s in [SenseLayout::Robot, SenseLayout::Sector] {
            out.push(g.clone().with_lookup_memory(m).with_sense_layout(s));
        }
    }
    if g.shader_path() == ShaderPath::Spirv {
        out.push(g.clone().with_shader_path(ShaderPath::Wgsl));
    }
    out
}

#[test]
fn the_pinned_games_match_the_cpu_in_every_layout() {
    // ctf gpu-check's games, held to the CPU as it does (the state hash, or the first difference);
    // CI runs this on lavapipe, SwiftShader and llvmpipe through OpenGL
    let Some(g) = gpu() else { return };
    let cpu = CpuBackend::new(None).unwrap();
    let mut checks = 0;
    for pinned in ctf_evo::conformance::PINNED {
        let batch = pinned.batch().unwrap();
        for layout in every_layout(&g) {
            let v = ctf_evo::conformance::compare(&cpu, &layout, &batch).unwrap();
            assert!(v.matches(), "{pinned} on {}: {:?}", layout.adapter(), v.difference);
            assert_eq!(v.state_hash, v.cpu_state_hash);
            checks += 1;
        }
    }
    common::notice(&format!("pinned games: {checks} of {checks} checks match on {}", g.adapter()));
}

#[test]
fn mixed_games_conform_in_every_layout() {
    // the conformance suite's mixed batches (every world, kb, idle, networks up to the caps) in the
    // pinned games' shapes (teams of 3 and 5), so that every layout's step compiles once for both
    let Some(g) = gpu() else { return };
    for layout in every_layout(&g) {
        assert!(conformance_of(&layout, &[3, 5], 12, 120) >= 24, "{}", layout.adapter());
    }
}
