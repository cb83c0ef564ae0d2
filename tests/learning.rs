//! Evolution learns: a short coevolution run on the defaults (population 16, 40 generations, games of
//! 500 steps, a fixed seed) ends with a champion that beats its first generation's champion and random
//! networks, by a margin, in three worlds it trained in or never saw, for each network kind. Every other
//! evolution test checks mechanics or determinism; this one fails when the method stops improving.

mod common;

use common::{run_ok, tmp_dir};
use serde_json::Value;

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

fn learns(network: &str) {
    let d = tmp_dir(network);
    let cfg = d.with_extension("toml");
    std::fs::write(&cfg, format!("[coevolution]\nnetwork = \"{network}\"\nhidden_rate = 0.5\n")).unwrap();
    let generations = GENERATIONS.to_string();
    run_ok(&[
        "evolve",
        "--pop",
        "16",
        "--generations",
        &generations,
        "--max-steps",
        STEPS,
        "--seed",
        "7",
        "--quiet",
        "--backend",
        "cpu",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        d.to_str().unwrap(),
    ]);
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
    std::fs::remove_file(cfg).ok();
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
