//! Evolution learns: a short coevolution run on the defaults (population 16, 40 generations, games of
//! 500 steps, a fixed seed) ends with a champion that beats its first generation's champion and random
//! networks, by a margin, in three worlds it trained in or never saw, for each network kind; and the
//! options move results the way the full runs measured (varied training mazes win in open rooms).
//! Every other evolution test checks mechanics or determinism; these fail when the method stops
//! improving or an option stops doing what it is for.

mod common;

use common::{run_ok, tmp_dir};
use ctf_evo::backend::{cpu::CpuBackend, Backend};
use ctf_evo::config::{Config, NetConfig};
use ctf_evo::game::{Batch, Controller, GameSpec};
use ctf_evo::net::Genome;
use ctf_evo::world;
use serde_json::Value;
use std::sync::Arc;

/// Generations of the run, and the steps of every game it and the tournaments play.
const GENERATIONS: u32 = 40;
const STEPS: &str = "500";
/// Games per tournament, in each of the worlds below.
const GAMES: u64 = 60;
/// 02-wall and 04-rooms (stages the run trains in) and eval-maze (never trained in).
const WORLDS: [&str; 3] = ["02", "04", "eval"];

/// The late champion's wins and losses, summed over [`WORLDS`], against each of `opponents`.
fn record_against(late: &str, opponents: &[&str]) -> Vec<(u64, u64)> {
    let mut sums = vec![(0, 0); opponents.len()];
    let games = GAMES.to_string();
    for w in WORLDS {
        let mut args = vec!["tournament", "--vs", late, "--world", w, "--max-steps", STEPS, "--games", &games];
        args.extend(["--json", "--backend", "cpu", "--controller"]);
        args.extend_from_slice(opponents);
        let v: Value = serde_json::from_str(&run_ok(&args)).unwrap();
        for (sum, r) in sums.iter_mut().zip(v["records"].as_array().unwrap()) {
            // the records are the opponents': their losses are the late champion's wins
            sum.0 += r["losses"].as_u64().unwrap();
            sum.1 += r["wins"].as_u64().unwrap();
        }
    }
    sums
}

/// A short run (population 16, [`GENERATIONS`], seed 7, `extra` flags after those) with the
/// `[coevolution]` lines `config`, into a new directory named `name`; returns the directory.
fn short_run(name: &str, config: &str, extra: &[&str]) -> std::path::PathBuf {
    let d = tmp_dir(name);
    let cfg = d.with_extension("toml");
    std::fs::write(&cfg, format!("[coevolution]\n{config}")).unwrap();
    let generations = GENERATIONS.to_string();
    let mut args = vec!["evolve", "--pop", "16", "--generations", &generations, "--max-steps", STEPS, "--seed", "7"];
    args.extend(["--quiet", "--backend", "cpu", "--config", cfg.to_str().unwrap(), "--out", d.to_str().unwrap()]);
    args.extend_from_slice(extra);
    run_ok(&args);
    std::fs::remove_file(cfg).ok();
    d
}

fn learns(network: &str) {
    let d = short_run(network, &format!("network = \"{network}\"\nhidden_rate = 0.5\n"), &[]);
    let hall = d.join("hall.jsonl");
    let (late, early) = (format!("{}@{GENERATIONS}", hall.display()), format!("{}@1", hall.display()));
    let opponents = [early.as_str(), "random:1", "random:2"];
    let records = record_against(&late, &opponents);
    let games = GAMES * WORLDS.len() as u64;
    for (who, (wins, losses)) in opponents.iter().zip(&records) {
        // measured: W − L of 37 to 45 of 180 against the first champion and random:1 on seed 7 (the
        // draws are games nobody finished in 500 steps)
        assert!(
            wins >= &(losses + 20) && *wins >= 2 * losses,
            "{network}: the champion of generation {GENERATIONS} against {who}: {wins} wins, {losses} losses of {games}"
        );
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_linear_run_learns() {
    learns("linear");
}

#[test]
fn a_run_with_hidden_pairs_learns() {
    learns("hidden");
}

#[test]
fn a_run_with_recurrent_pairs_learns() {
    learns("recurrent");
}

#[test]
fn training_mazes_of_varied_shape_win_in_open_rooms() {
    // coevolution.maze_shapes: all-in-one runs that train in generated mazes like world 7 or of varied
    // shape, their last champions against each other in a world of open rooms neither trained in
    // (`ctf worlds generate 1004 --varied`, 48 × 30, rooms five cells wide). Measured: 31–5–84 on seed
    // 7; on seeds 8, 9, 10 8–1, 40–18, 45–16 (in 07-maze itself the two were even: 26–27, 0–6, 16–33,
    // 19–12), as in the full runs of docs/REPRODUCTION.md ("Generated training mazes")
    let open = tmp_dir("open-rooms").with_extension("txt");
    std::fs::write(&open, run_ok(&["worlds", "generate", "1004", "--varied"])).unwrap();
    let all_in_one = ["--mode", "all-in-one"];
    let maze7 = short_run("shapes-world-7", "maze_shapes = \"world-7\"\n", &all_in_one);
    let varied = short_run("shapes-varied", "maze_shapes = \"varied\"\n", &all_in_one);
    let last = |d: &std::path::Path| format!("{}@{GENERATIONS}", d.join("hall.jsonl").display());
    let (v, w) = (last(&varied), last(&maze7));
    let games = (2 * GAMES).to_string();
    let mut args = vec!["tournament", "--controller", &v, "--vs", &w, "--world", open.to_str().unwrap()];
    args.extend(["--max-steps", STEPS, "--games", &games, "--json", "--backend", "cpu"]);
    let r: Value = serde_json::from_str(&run_ok(&args)).unwrap();
    let (wins, losses) = (r["records"][0]["wins"].as_u64().unwrap(), r["records"][0]["losses"].as_u64().unwrap());
    assert!(
        wins >= losses + 10 && wins >= 2 * losses,
        "varied training mazes against world 7's in open rooms: {wins} wins, {losses} losses of {games}"
    );
    for d in [maze7, varied] {
        std::fs::remove_dir_all(d).ok();
    }
    std::fs::remove_file(open).ok();
}

/// Mean path per game (units) of each rank of `net`'s team, over 60 games of 400 steps against kb in
/// eval-maze (colours alternating).
fn paths_by_rank(net: &Genome) -> Vec<f64> {
    let mut cfg = Config::default();
    cfg.game.max_steps = 400;
    let cfg = cfg.validated().unwrap();
    let worlds = [world::evaluation_world()];
    let n = Controller::Net(Arc::new(net.clone()));
    let specs: Vec<GameSpec> = (0..60)
        .map(|i| {
            let (red, green) = if i % 2 == 0 { (n.clone(), Controller::Kb) } else { (Controller::Kb, n.clone()) };
            GameSpec { world: 0, start_seed: 7000 + i as u64, red, green }
        })
        .collect();
    let mut batch = Batch::new(&cfg, &worlds, &specs).unwrap();
    let cpu = CpuBackend::new(None).unwrap();
    let k = 3;
    let mut paths = vec![0.0; k];
    for _ in 0..400 {
        let before = batch.robots.clone();
        cpu.play_steps(&mut batch, 1).unwrap();
        for g in 0..specs.len() {
            let t = g % 2; // the network's team
            for (r, path) in paths.iter_mut().enumerate() {
                let i = g * 2 * k + t * k + r;
                let (a, b) = (before[i], batch.robots[i]);
                *path += (((b.x - a.x) as f64).powi(2) + ((b.y - a.y) as f64).powi(2)).sqrt() / 65536.0;
            }
        }
    }
    paths.iter().map(|p| p / specs.len() as f64).collect()
}

/// The last generation's champion of run directory `d`.
fn last_champion(d: &std::path::Path) -> Genome {
    let hall = std::fs::read_to_string(d.join("hall.jsonl")).unwrap();
    let last: Value = serde_json::from_str(hall.lines().last().unwrap()).unwrap();
    Genome::from_value(last["genome"].clone(), &NetConfig::default()).unwrap()
}

#[test]
fn the_role_input_makes_teammates_travel_differently() {
    // coevolution.role_rate: the robots of a team run one network; without the role input they differ
    // only by where they start, with it the ranks can learn different ways. Measured (seed 7, the longest
    // rank's path over the shortest): 5.3 with role_rate 0.5, 1.18 without; on seeds 8 and 9 1.5 and 3.9
    // against 1.08 and 1.22
    let spread = |p: &[f64]| p.iter().cloned().fold(0.0, f64::max) / p.iter().cloned().fold(f64::MAX, f64::min);
    let plain = short_run("roles-none", "", &[]);
    let roles = short_run("roles", "role_rate = 0.5\n", &[]);
    let (without, with) = (last_champion(&plain), last_champion(&roles));
    assert!(!without.uses_role() && with.uses_role());
    let (a, b) = (paths_by_rank(&without), paths_by_rank(&with));
    assert!(spread(&a) < 1.5 && spread(&b) > 2.0, "paths by rank: without the role {a:?}, with it {b:?}");
    for d in [plain, roles] {
        std::fs::remove_dir_all(d).ok();
    }
}
