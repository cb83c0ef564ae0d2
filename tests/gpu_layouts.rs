//! The GPU step in every layout against the CPU: the pinned games of `ctf gpu-check` and the
//! conformance suite's mixed batches, in both lookup layouts, both sensing layouts and (on Vulkan)
//! both ways of compiling the shader. Small enough to run on every implementation: CI runs this file
//! on lavapipe, SwiftShader and llvmpipe through OpenGL (.ci/run).

mod common;

use common::{conformance_of, gpu};
use ctf_evo::backend::cpu::CpuBackend;

#[test]
fn the_pinned_games_match_the_cpu_in_every_layout() {
    // ctf gpu-check's games, held to the CPU as it does (the state hash, or the first difference);
    // CI runs this on lavapipe, SwiftShader and llvmpipe through OpenGL
    let Some(g) = gpu() else { return };
    let cpu = CpuBackend::new(None).unwrap();
    let mut checks = 0;
    for pinned in ctf_evo::conformance::PINNED {
        let batch = pinned.batch().unwrap();
        for layout in g.every_layout() {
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
    // (in the other order from the pinned games' test, which runs beside this one: on SwiftShader,
    // which keeps no compiled shaders between processes, the two then compile different steps at once)
    let Some(g) = gpu() else { return };
    for layout in g.every_layout().into_iter().rev() {
        assert!(conformance_of(&layout, &[5, 3], 12, 120) >= 24, "{}", layout.adapter());
    }
}
