//! The oracle (src/oracle.rs), the map-aware ceiling: what docs/GAME.md measures of it, as bounds; its
//! games the same whatever batch, thread count or restart they are played in; its name wherever a
//! controller is named. (CPU = GPU: tests/gpu.rs `the_oracle_conforms`.)

mod common;

use common::{all_worlds, ctf};
use ctf_evo::backend::{cpu::CpuBackend, Backend};
use ctf_evo::config::Config;
use ctf_evo::eval;
use ctf_evo::game::{Batch, Controller, GameSpec};
use ctf_evo::result::Winner;
use ctf_evo::rng::derive;
use ctf_evo::world;

fn against_idle(w: &str, games: u64) -> Batch {
    let cfg = Config::default().validated().unwrap();
    let specs: Vec<GameSpec> = (0..games)
        .map(|i| GameSpec { world: 0, start_seed: derive(1, i), red: Controller::Oracle, green: Controller::Idle })
        .collect();
    let mut b = Batch::new(&cfg, &[world::resolve(w).unwrap()], &specs).unwrap();
    CpuBackend::new(None).unwrap().play(&mut b).unwrap();
    b
}

#[test]
fn the_oracle_captures_against_idle_in_every_kind_of_world() {
    // docs/GAME.md's figures (100 starts each: 99, 100, 91, 86, 98 %) as lower bounds, and faster than
    // kb's 1000-step limit by far
    for (w, min) in [("01", 95), ("04", 95), ("07", 85), ("eval-maze", 80), ("worlds/unseen-halls.txt", 93)] {
        let b = against_idle(w, 100);
        let r = b.results();
        let wins = r.iter().filter(|r| r.outcome == Winner::Red).count();
        assert!(wins >= min, "the oracle captured in {wins}/100 games against idle in {w}");
        let mut steps: Vec<u32> = r.iter().filter_map(|r| r.capture_step).collect();
        steps.sort();
        assert!(steps[steps.len() / 2] < 300, "median capture step {} in {w}", steps[steps.len() / 2]);
    }
}

#[test]
fn the_oracle_beats_kb_over_the_evaluation_starts() {
    // 148-59-33 measured (docs/GAME.md); kb against itself wins about as often as it loses
    let cfg = Config::default().validated().unwrap();
    let entrants = [("oracle".to_string(), Controller::Oracle), ("kb".to_string(), Controller::Kb)];
    let cpu = CpuBackend::new(None).unwrap();
    let r = eval::tournament(&cfg, &world::evaluation_world(), &entrants, &Controller::Kb, 240, 240, &cpu).unwrap();
    assert!(r[0].wins >= 130 && r[0].wins >= 2 * r[0].losses, "oracle vs kb {:?}", r[0]);
    assert!(r[0].wins >= r[1].wins + 50, "oracle {} wins, kb {} wins against kb", r[0].wins, r[1].wins);
}

#[test]
fn oracle_games_do_not_depend_on_their_batch_threads_or_restarts() {
    let cfg = Config::default().validated().unwrap();
    let worlds = all_worlds();
    let net = Controller::Net(std::sync::Arc::new(ctf_evo::net::Genome::random_default(3)));
    let sides = [Controller::Oracle, Controller::Kb, Controller::Idle, net];
    let specs: Vec<GameSpec> = (0..40)
        .map(|i| GameSpec {
            world: i % worlds.len(),
            start_seed: derive(9, i as u64),
            red: sides[i % 4].clone(),
            green: sides[(i / 4 + 1) % 4].clone(),
        })
        .collect();
    assert!(specs.iter().any(|s| matches!((&s.red, &s.green), (Controller::Oracle, Controller::Oracle))));
    let whole = {
        let mut b = Batch::new(&cfg, &worlds, &specs).unwrap();
        CpuBackend::new(Some(1)).unwrap().play(&mut b).unwrap();
        b
    };
    let mut two = Batch::new(&cfg, &worlds, &specs).unwrap();
    CpuBackend::new(Some(2)).unwrap().play(&mut two).unwrap();
    assert_eq!(two.state_hash(), whole.state_hash());
    // in parts: each sub-batch carries the fields its games follow, and only those
    let mut parts = Batch::new(&cfg, &worlds, &specs).unwrap();
    for r in [0..9, 9..10, 10..40] {
        let mut sub = parts.sub_batch(r.clone());
        let oracles = specs[r.clone()].iter().map(|s| s.red.is_oracle() as usize + s.green.is_oracle() as usize);
        assert!(sub.fields.len() <= oracles.sum::<usize>());
        CpuBackend::new(None).unwrap().play(&mut sub).unwrap();
        parts.merge(r, &sub);
    }
    assert_eq!(parts.results(), whole.results());
    // alone, one game at a time
    for i in [0, 4, 5, 21] {
        let mut alone = Batch::new(&cfg, &worlds, &specs[i..i + 1]).unwrap();
        CpuBackend::new(None).unwrap().play(&mut alone).unwrap();
        assert_eq!(alone.results()[0], whole.results()[i], "game {i}");
    }
    // begun again at another game's start, an oracle follows the field of its new goals
    let mut b = Batch::new(&cfg, &worlds, &specs[..1]).unwrap();
    let other = ctf_evo::start::make_start(&worlds[0], &cfg.game, specs[8].start_seed).unwrap();
    b.restart(0, &other);
    CpuBackend::new(None).unwrap().play(&mut b).unwrap();
    let mut fresh =
        Batch::new(&cfg, &worlds, &[GameSpec { start_seed: specs[8].start_seed, ..specs[0].clone() }]).unwrap();
    CpuBackend::new(None).unwrap().play(&mut fresh).unwrap();
    assert_eq!((b.results(), &b.robots), (fresh.results(), &fresh.robots));
    // restarted many times, it keeps no more fields than it needs
    for k in 0..300 {
        let s = ctf_evo::start::make_start(&worlds[0], &cfg.game, derive(77, k)).unwrap();
        b.restart(0, &s);
    }
    assert!(b.fields.len() <= 2 + 64, "{} fields kept for one game", b.fields.len());
}

#[test]
fn oracle_is_a_controller_name_on_the_command_line() {
    let out =
        ctf(&["play", "--world", "04", "--red", "oracle", "--green", "idle", "--games", "20", "--backend", "cpu"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{text}");
    assert!(text.contains("red oracle vs green idle") && text.contains("red wins 20,"), "{text}");
    let out = ctf(&["tournament", "--controller", "oracle", "--vs", "oracle", "--games", "4", "--world", "01"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out = ctf(&["play", "--red", "orakel"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("oracle"), "{err}");
}
