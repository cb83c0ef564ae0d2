//! The conformance suite shared by every backend's tests (as burn instantiates one suite per backend):
//! mixed batches across all worlds, team sizes and controllers, and a bit-for-bit comparison; and
//! (run.rs) running the `ctf` binary.
#![allow(dead_code)]

mod run;
// not every test file uses each of them
#[allow(unused_imports)]
pub use run::{
    assert_same_run, csv_without_seconds, ctf, evolve_quick, evolve_small, ok, run_ok, tmp_dir, tmp_file, QUICK_FLAGS,
    RUN_FILES,
};

use ctf_evo::backend::{cpu::CpuBackend, gpu::GpuBackend, Backend};
use ctf_evo::config::Config;
use ctf_evo::game::{Batch, Controller, GameSpec, RUNNING};
use ctf_evo::net::Genome;
use ctf_evo::rng::Rng;
use ctf_evo::world;
use std::sync::Arc;
use std::sync::OnceLock;

/// The GPU `opened` gave, or None having said loudly that the test is skipped; under
/// `CTF_REQUIRE_GPU=1` (as in CI, which installs lavapipe) a missing adapter fails the test instead.
pub fn gpu_or_skip(opened: &Result<GpuBackend, String>) -> Option<GpuBackend> {
    match opened {
        Ok(g) => Some(g.clone()),
        Err(e) => {
            if std::env::var("CTF_REQUIRE_GPU").is_ok_and(|v| v == "1") {
                panic!("CTF_REQUIRE_GPU=1 but no GPU adapter: {e}");
            }
            skip_notice(&format!(
                "SKIPPING GPU TEST: no GPU adapter ({e}). Set CTF_REQUIRE_GPU=1 to make this a failure."
            ));
            None
        }
    }
}

/// The test binary's GPU: one device, whose clones share the steps compiled for each batch shape (an
/// unrolled step takes a second or more to compile on lavapipe). None, having said why, without one.
pub fn gpu() -> Option<GpuBackend> {
    static SHARED: OnceLock<Result<GpuBackend, String>> = OnceLock::new();
    let g = gpu_or_skip(SHARED.get_or_init(|| GpuBackend::new(true).map_err(|e| format!("{e:#}"))))?;
    static SAID: std::sync::Once = std::sync::Once::new();
    SAID.call_once(|| notice(&format!("GPU tests on {}", g.adapter())));
    Some(g)
}

/// Every file directly in `d` with its bytes, sorted by path: a directory compared before and after.
/// The lock file is left out: each writer that takes the lock writes its own pid there.
pub fn snapshot(d: &std::path::Path) -> Vec<(std::path::PathBuf, Vec<u8>)> {
    let mut files: Vec<_> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.file_name().is_none_or(|n| n != ctf_evo::lock::LOCK_FILE))
        .map(|p| (p.clone(), std::fs::read(&p).unwrap()))
        .collect();
    files.sort();
    files
}

/// Say that (part of) a test did not run, past the harness's capture: `eprintln!` output is shown
/// only for failing tests, so a skip would read as a plain `ok`; a direct write to stderr is not
/// captured and shows on every run.
pub fn skip_notice(what: &str) {
    notice(&format!("\n*** {what} ***\n"));
}

/// A line on stderr past the harness's capture (see [`skip_notice`]).
pub fn notice(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr(), "{line}");
}

/// The pinned game of the CLI contract: `ctf play` with these arguments and `--backend B` gives
/// [`PINNED_STATE_HASH`] on every backend.
pub const PINNED_PLAY: [&str; 12] =
    ["play", "--world", "06", "--red", "kb", "--green", "random:3", "--games", "20", "--seed", "11", "--json"];
pub const PINNED_STATE_HASH: &str = "3e4802e2ca7372ce";

pub fn all_worlds() -> Vec<world::World> {
    let mut w = world::training_worlds();
    w.push(world::evaluation_world());
    w
}

/// The config and specs of `n` games with team size `k` across every world, controllers mixed: kb, idle,
/// and random networks from 2 connections to the caps (256 hidden neurons, 2048 connections), game 0's
/// red team exactly at the caps.
pub fn mixed_specs(k: u32, n: usize, max_steps: u32, seed: u64, n_worlds: usize) -> (Config, Vec<GameSpec>) {
    let mut cfg = Config::default();
    cfg.game.team_size = k;
    cfg.game.max_steps = max_steps;
    let mut rng = Rng::new(seed, 11);
    let specs = (0..n)
        .map(|i| {
            let mut pick = |j: usize| match (i * 2 + j) % 6 {
                // game 0's red team is a genome exactly at the caps, so every batch has one
                _ if i == 0 && j == 0 => Controller::Net(Arc::new(Genome::random(&mut rng, 256, 2048))),
                0 => Controller::Kb,
                1 => Controller::Idle,
                2 => Controller::Net(Arc::new(Genome::random(&mut rng, 0, 2))),
                3 => Controller::Net(Arc::new(Genome::random_default(rng.next_u64()))),
                4 => {
                    let (hidden, conns) = (1 + rng.below(12) as usize, 30 + rng.below(200) as usize);
                    Controller::Net(Arc::new(Genome::random(&mut rng, hidden, conns)))
                }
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

pub fn mixed(k: u32, n: usize, max_steps: u32, seed: u64) -> Batch {
    let worlds = all_worlds();
    let (cfg, specs) = mixed_specs(k, n, max_steps, seed, worlds.len());
    Batch::new(&cfg.validated().unwrap(), &worlds, &specs).unwrap()
}

/// One mixed batch per team size 1 to 8.
pub fn mixed_batches(games_per_size: usize, max_steps: u32) -> Vec<Batch> {
    (1..=8u32).map(|k| mixed(k, games_per_size, max_steps, k as u64)).collect()
}

pub fn assert_same(want: &Batch, got: &Batch, what: &str) {
    for (i, (a, b)) in want.games.iter().zip(&got.games).enumerate() {
        assert_eq!(a, b, "{what}: game {i} header differs");
    }
    let per = want.robots_per_game();
    for (i, (a, b)) in want.robots.iter().zip(&got.robots).enumerate() {
        assert_eq!(a, b, "{what}: game {} robot {} differs", i / per, i % per);
    }
    assert_eq!(want.activations, got.activations, "{what}: activations differ");
    assert_eq!(want.results(), got.results(), "{what}: results differ");
    assert_eq!(want.state_hash(), got.state_hash(), "{what}: state_hash differs");
}

/// The conformance suite: every mixed batch played to the end by `backend` and by the CPU reference
/// (scalar path) on one thread must agree bit for bit, and so must playing it in chunks of 37 steps. Returns the number of
/// games compared.
pub fn conformance(backend: &dyn Backend, games_per_size: usize, max_steps: u32) -> usize {
    conformance_of(backend, &[1, 2, 3, 4, 5, 6, 7, 8], games_per_size, max_steps)
}

/// [`conformance`] for the team sizes `sizes` only.
pub fn conformance_of(backend: &dyn Backend, sizes: &[u32], games_per_size: usize, max_steps: u32) -> usize {
    let reference = CpuBackend::with_path(Some(1), ctf_evo::lanes::SimdPath::Scalar).unwrap();
    let mut games = 0;
    for &k in sizes {
        let batch = mixed(k, games_per_size, max_steps, k as u64);
        let k = k as usize - 1;
        let mut want = batch.clone();
        reference.play(&mut want).unwrap();
        assert!(want.games.iter().all(|g| g.outcome != RUNNING));
        let mut got = batch.clone();
        backend.play(&mut got).unwrap();
        assert_same(&want, &got, &format!("team size {} on {}", k + 1, backend.name()));
        let mut chunked = batch.clone();
        while chunked.games.iter().any(|g| g.outcome == RUNNING) {
            backend.play_steps(&mut chunked, 37).unwrap();
        }
        assert_same(&want, &chunked, &format!("team size {} in chunks on {}", k + 1, backend.name()));
        // the outcome records alone (what evolve and tournaments read back), and their results
        let outcomes = backend.play_outcomes(batch.clone()).unwrap();
        assert_eq!(outcomes, want.outcomes(), "outcome records, team size {} on {}", k + 1, backend.name());
        let results: Vec<_> = outcomes.iter().map(|o| o.result()).collect();
        assert_eq!(results, want.results());
        games += batch.games.len();
    }
    games
}

/// A config file for quick coevolution runs in tests: the defaults but a champion panel of three with
/// few games, so that a run of a few generations is not dominated by its champion's pick.
pub fn quick_config() -> std::path::PathBuf {
    let p = std::env::temp_dir().join(format!("ctf-quick-{}.toml", std::process::id()));
    if !p.exists() {
        let tmp = p.with_extension(
            format!("{:?}.tmp", std::thread::current().id()).replace(|c: char| !c.is_alphanumeric() && c != '.', ""),
        );
        std::fs::write(
            &tmp,
            "[coevolution]\npanel_size = 3\npanel_pairs = 1\nfinalists = 2\nprogress_every = 5\nprogress_games = 4\n",
        )
        .unwrap();
        std::fs::rename(&tmp, &p).unwrap();
    }
    p
}

/// A small paper-method run: population 10, games of 150 steps.
pub fn paper_config() -> Config {
    let mut cfg = Config::default();
    cfg.evolve.method = ctf_evo::config::Method::Paper;
    cfg.evolve.population = 10;
    cfg.game.max_steps = 150;
    cfg
}

/// A small coevolution run: population 10, games of 150 steps, 3 peers, 2 hall-of-fame opponents.
pub fn coevolution_config() -> Config {
    let mut cfg = Config::default();
    cfg.evolve.population = 10;
    cfg.game.max_steps = 150;
    cfg.coevolution.peers = 3;
    cfg.coevolution.hall_opponents = 2;
    cfg
}
