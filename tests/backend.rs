//! Backend conformance (SPEC §5–§6): a mixed batch played by every backend configuration must give
//! identical outcomes, capture steps, statistics, final states and `state_hash`. As in burn, one suite
//! is instantiated per backend; today the backends are the CPU reference at several thread counts, each
//! compared with a single-threaded run.

use ctf_evo::backend::{cpu::CpuBackend, Backend};
use ctf_evo::config::Config;
use ctf_evo::game::{Batch, Controller, GameSpec};
use ctf_evo::net::Genome;
use ctf_evo::rng::Rng;
use ctf_evo::world;
use std::sync::Arc;

fn all_worlds() -> Vec<world::World> {
    let mut worlds = world::training_worlds();
    worlds.push(world::evaluation_world());
    worlds
}

/// The config and specs of `n` games with team size `k` across every world, controllers mixed: tiny and
/// capped random networks (up to 256 hidden, 2048 connections), the knowledge-based controller, idle.
fn mixed_specs(k: u32, n: usize, n_worlds: usize) -> (Config, Vec<GameSpec>) {
    let mut cfg = Config::default();
    cfg.game.team_size = k;
    cfg.game.max_steps = 400;
    let mut rng = Rng::new(k as u64, 3);
    let specs = (0..n)
        .map(|i| {
            let mut pick = |j: usize| match (i * 2 + j) % 5 {
                0 => Controller::Kb,
                1 => Controller::Idle,
                2 => Controller::Net(Arc::new(Genome::random(&mut rng, 0, 3))),
                3 => Controller::Net(Arc::new(Genome::random_default(rng.next_u64()))),
                _ => {
                    let hidden = rng.below(257) as usize;
                    let conns = 1 + rng.below(2048) as usize;
                    Controller::Net(Arc::new(Genome::random(&mut rng, hidden, conns)))
                }
            };
            let (red, green) = (pick(0), pick(1));
            GameSpec { world: i % n_worlds, start_seed: rng.next_u64(), red, green }
        })
        .collect();
    (cfg, specs)
}

/// One batch per team size 1 to 8.
fn mixed_batches(games_per_size: usize) -> Vec<Batch> {
    let worlds = all_worlds();
    (1..=8u32)
        .map(|k| {
            let (cfg, specs) = mixed_specs(k, games_per_size, worlds.len());
            Batch::new(&cfg, &worlds, &specs).unwrap()
        })
        .collect()
}

/// The conformance suite: `make()` builds the backend under test; the reference is the CPU backend on
/// one thread, stepping each game straight to its end.
fn conformance(make: &dyn Fn() -> Box<dyn Backend>, games_per_size: usize) {
    let reference = CpuBackend::new(Some(1)).unwrap();
    let backend = make();
    for (k, batch) in mixed_batches(games_per_size).into_iter().enumerate() {
        let mut want = batch.clone();
        reference.play(&mut want).unwrap();
        let mut got = batch.clone();
        backend.play(&mut got).unwrap();
        assert_eq!(got.results(), want.results(), "team size {}: results differ on {}", k + 1, backend.name());
        assert_eq!(got.games, want.games, "team size {}: game states differ", k + 1);
        assert_eq!(got.robots, want.robots, "team size {}: robot states differ", k + 1);
        assert_eq!(got.activations, want.activations, "team size {}: activations differ", k + 1);
        assert_eq!(got.state_hash(), want.state_hash());
        // in chunks of a few steps (as the GPU will run them) nothing changes either
        let mut chunked = batch.clone();
        while chunked.games.iter().any(|g| g.outcome == ctf_evo::game::RUNNING) {
            backend.play_steps(&mut chunked, 37).unwrap();
        }
        assert_eq!(chunked.state_hash(), want.state_hash(), "team size {}: chunked play differs", k + 1);
    }
}

#[test]
fn cpu_two_threads_conforms() {
    conformance(&|| Box::new(CpuBackend::new(Some(2)).unwrap()), 40);
}

#[test]
fn cpu_three_threads_conforms() {
    conformance(&|| Box::new(CpuBackend::new(Some(3)).unwrap()), 40);
}

#[test]
fn cpu_global_pool_conforms() {
    conformance(&|| Box::new(CpuBackend::new(None).unwrap()), 40);
}

#[test]
fn batch_composition_does_not_change_a_game() {
    // a game's result depends only on its own spec, not on which other games share the batch
    let batches = mixed_batches(24);
    let be = CpuBackend::new(None).unwrap();
    let mut full = batches[2].clone();
    be.play(&mut full).unwrap();
    let all = full.results();
    let worlds = all_worlds();
    let (cfg, specs) = mixed_specs(3, 24, worlds.len());
    for i in [0usize, 5, 23] {
        let mut alone = Batch::new(&cfg, &worlds, &specs[i..i + 1]).unwrap();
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
        let specs: Vec<GameSpec> = (0..100).map(|i| GameSpec { world: 0, start_seed: ctf_evo::rng::derive(1, i), red: Controller::Kb, green: Controller::Idle }).collect();
        let mut b = Batch::new(&cfg, &[wd], &specs).unwrap();
        be.play(&mut b).unwrap();
        let wins = b.results().iter().filter(|r| r.outcome == "red").count();
        assert!(wins as f64 >= 100.0 * min_rate, "kb won only {wins}/100 against idle in world {w}");
    }
}

#[test]
fn sub_batches_played_apart_and_merged_equal_the_whole() {
    let be = CpuBackend::new(None).unwrap();
    for batch in mixed_batches(30).into_iter().step_by(3) {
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
