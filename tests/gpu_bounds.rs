//! The GPU step generated for other bounds of a game's arrays than src/layout.rs's: every size the
//! shaders hold (the robots of a game, the circles a robot senses, a robot's values) comes from the
//! generated header (`WgslHeader`), so a step generated for teams of up to 5 and 300 hidden neurons
//! plays the very games of the crate's own; a batch beyond a step's bounds is refused, not played.

mod common;

use common::{conformance_of, gpu};
use ctf_evo::backend::cpu::CpuBackend;
use ctf_evo::backend::Backend;
use ctf_evo::conformance::{compare, PINNED};
use ctf_evo::layout::WgslHeader;

#[test]
fn the_step_generated_for_other_bounds_plays_the_same_games() {
    let Some(g) = gpu() else { return };
    let cpu = CpuBackend::new(None).unwrap();
    // teams of 5 fill the arrays; the networks' caps (256 hidden) stay below the bound
    let g = g.with_header(WgslHeader { max_team_size: 5, max_hidden: 300 });
    for pinned in PINNED {
        let v = compare(&cpu, &g, &pinned.batch().unwrap()).unwrap();
        assert!(v.matches(), "{pinned} for other bounds on {}: {:?}", g.adapter(), v.difference);
    }
    assert!(conformance_of(&g, &[5, 3], 8, 120) >= 16);
}

#[test]
fn a_batch_beyond_the_steps_bounds_is_refused() {
    let Some(g) = gpu() else { return };
    let batch = PINNED[0].batch().unwrap();
    for (header, what) in [
        (WgslHeader { max_team_size: 2, max_hidden: 256 }, "teams of 3"),
        (WgslHeader { max_team_size: 8, max_hidden: 0 }, "hidden neurons"),
    ] {
        let mut b = batch.clone();
        let err = format!("{:#}", g.clone().with_header(header).play(&mut b).unwrap_err());
        assert!(err.contains(what) && err.contains("at most"), "{err}");
        assert_eq!(b.games, batch.games, "nothing was played");
    }
}
