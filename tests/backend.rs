//! Backend conformance (docs/DESIGN.md, "Backends"): a mixed batch played by every backend configuration must give
//! identical outcomes, capture steps, statistics, final states and `state_hash`. As in burn, one suite
//! (tests/common) is instantiated per backend: here the CPU reference at several thread counts; the GPU
//! backend in tests/gpu.rs.

mod common;

use common::{all_worlds, conformance, mixed_batches, mixed_specs};
use ctf_evo::backend::{cpu::CpuBackend, Backend};
use ctf_evo::config::Config;
use ctf_evo::game::{Batch, Controller, GameSpec};
use ctf_evo::world;

#[test]
fn cpu_two_threads_conforms() {
    conformance(&CpuBackend::new(Some(2)).unwrap(), 40, 400);
}

#[test]
fn cpu_three_threads_conforms() {
    conformance(&CpuBackend::new(Some(3)).unwrap(), 40, 400);
}

#[test]
fn cpu_global_pool_conforms() {
    conformance(&CpuBackend::new(None).unwrap(), 40, 400);
}

#[test]
fn batch_composition_does_not_change_a_game() {
    // a game's result depends only on its own spec, not on which other games share the batch
    let batches = mixed_batches(24, 400);
    let be = CpuBackend::new(None).unwrap();
    let mut full = batches[2].clone();
    be.play(&mut full).unwrap();
    let all = full.results();
    let worlds = all_worlds();
    let (cfg, specs) = mixed_specs(3, 24, 400, 3, worlds.len());
    for i in [0usize, 5, 23] {
        let mut alone = Batch::new(&cfg.validated().unwrap(), &worlds, &specs[i..i + 1]).unwrap();
        be.play(&mut alone).unwrap();
        assert_eq!(alone.results()[0], all[i], "game {i}");
    }
}

#[test]
fn knowledge_based_controller_abilities_hold() {
    // The README's measured abilities, as lower bounds: against an idle team over 100 seeded starts.
    let cfg = Config::default();
    let be = CpuBackend::new(None).unwrap();
    for (w, min_rate) in [("01", 0.9), ("04", 0.6), ("07", 0.2)] {
        let wd = world::resolve(w).unwrap();
        let specs: Vec<GameSpec> = (0..100)
            .map(|i| GameSpec {
                world: 0,
                start_seed: ctf_evo::rng::derive(1, i),
                red: Controller::Kb,
                green: Controller::Idle,
            })
            .collect();
        let mut b = Batch::new(&cfg.validated().unwrap(), &[wd], &specs).unwrap();
        be.play(&mut b).unwrap();
        let wins = b.results().iter().filter(|r| r.outcome == ctf_evo::result::Winner::Red).count();
        assert!(wins as f64 >= 100.0 * min_rate, "kb won only {wins}/100 against idle in world {w}");
    }
}

#[test]
fn sub_batches_played_apart_and_merged_equal_the_whole() {
    let be = CpuBackend::new(None).unwrap();
    for batch in mixed_batches(30, 400).into_iter().step_by(3) {
        let mut whole = batch.clone();
        be.play(&mut whole).unwrap();
        let mut parts = batch.clone();
        for r in [0..7, 7..8, 8..30] {
            let mut sub = parts.sub_batch(r.clone());
            assert!(sub.nets.headers.len() <= 2 * r.len(), "only the genomes the games use are packed");
            be.play(&mut sub).unwrap();
            parts.merge(r, &sub);
        }
        assert_eq!(parts.state_hash(), whole.state_hash());
        assert_eq!(parts.results(), whole.results());
    }
}

#[test]
fn every_conformance_batch_holds_a_genome_exactly_at_the_caps() {
    for b in common::mixed_batches(4, 10) {
        let at_caps = b.nets.headers.iter().any(|h| {
            let neurons = &b.nets.neurons[h.neuron_offset as usize..][..h.hidden as usize + 2];
            let conns: u32 = neurons.iter().map(|[a, e]| e - a).sum();
            h.hidden == 256 && conns as usize == ctf_evo::net::MAX_CONNECTIONS
        });
        assert!(at_caps, "team size {}: no genome at 256 hidden neurons and 2048 connections", b.params.team_size);
    }
}
