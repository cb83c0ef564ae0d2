//! The command-line contract (docs/USAGE.md): `play --json` fields, reproducible hashes, replays and their
//! pictures, `bench --json`, and clear errors with a non-zero exit for bad input.

mod common;

use common::{ctf, tmp_dir, tmp_file as tmp};
use serde_json::Value;

fn json(args: &[&str]) -> Value {
    let out = ctf(args);
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn play_json_carries_the_contract_fields_and_is_reproducible() {
    let args = [
        "play",
        "--world",
        "04",
        "--red",
        "kb",
        "--green",
        "random:7",
        "--games",
        "30",
        "--seed",
        "5",
        "--json",
        "--backend",
        "cpu",
    ];
    let a = json(&args);
    for key in ["games", "red_wins", "green_wins", "draws", "state_hash", "backend", "config", "results"] {
        assert!(a.get(key).is_some(), "missing {key}: {a}");
    }
    let n = |k: &str| a[k].as_u64().unwrap();
    assert_eq!(n("games"), 30);
    assert_eq!(n("red_wins") + n("green_wins") + n("draws"), 30);
    assert_eq!(a["results"].as_array().unwrap().len(), 30);
    assert!(n("red_wins") > n("green_wins"), "kb should beat a random network: {a}");
    let h = a["state_hash"].as_str().unwrap();
    assert_eq!(h.len(), 16);
    // same run on one thread and on the default pool: same hash
    let mut one: Vec<&str> = args.to_vec();
    one.extend(["--threads", "1"]);
    assert_eq!(json(&one)["state_hash"], a["state_hash"]);
    // another seed: other games
    let mut other: Vec<&str> = args.to_vec();
    other[10] = "6";
    assert_ne!(json(&other)["state_hash"], a["state_hash"]);
    // team size from the flag reaches the game
    let mut k1: Vec<&str> = args.to_vec();
    k1.extend(["--team-size", "1"]);
    let b = json(&k1);
    assert_eq!(b["config"]["game"]["team_size"], 1);
    assert_ne!(b["state_hash"], a["state_hash"]);
}

#[test]
fn replay_renders_to_svg_and_png() {
    let replay = tmp("game.json");
    let out = ctf(&[
        "play",
        "--world",
        "02",
        "--games",
        "1",
        "--seed",
        "2",
        "--backend",
        "cpu",
        "--replay",
        replay.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: Value = serde_json::from_str(&std::fs::read_to_string(&replay).unwrap()).unwrap();
    assert_eq!(r["version"], 2);
    let frames = r["games"][0]["poses"].as_array().unwrap();
    assert_eq!(frames[0].as_array().unwrap().len(), 6);
    // frame 0 is the start, then one frame per step played
    let steps = frames.len() - 1;
    assert!((1..=1000).contains(&steps));
    let svg = tmp("game.svg");
    let png = tmp("game.png");
    assert!(ctf(&["render", replay.to_str().unwrap(), "-o", svg.to_str().unwrap()]).status.success());
    assert!(ctf(&["render", replay.to_str().unwrap(), "-o", png.to_str().unwrap()]).status.success());
    let s = std::fs::read_to_string(&svg).unwrap();
    assert_eq!(s.matches("<polyline").count(), 6, "one path per robot");
    assert!(s.contains("#c62828") && s.contains("#2e7d32"), "team colours");
    let p = std::fs::read(&png).unwrap();
    assert_eq!(&p[..8], b"\x89PNG\r\n\x1a\n");
    assert!(p.len() > 2000);
    // a huge team size is refused, not overflowed, and the picture is left as it was
    let good = std::fs::read_to_string(&replay).unwrap();
    let before = std::fs::read(&svg).unwrap();
    for k in ["9", "0", "9223372036854775808", "18446744073709551615"] {
        let mut v: Value = serde_json::from_str(&good).unwrap();
        v["team_size"] = serde_json::from_str(k).unwrap();
        std::fs::write(&replay, serde_json::to_string(&v).unwrap()).unwrap();
        let out = ctf(&["render", replay.to_str().unwrap(), "-o", svg.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains("game.json") && err.contains("team_size"), "{k}: {err}");
        assert_eq!(std::fs::read(&svg).unwrap(), before);
    }
    // a broken replay is refused with the file named
    std::fs::write(&replay, "{\"format\": 3}").unwrap();
    let out = ctf(&["render", replay.to_str().unwrap(), "-o", svg.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("game.json"));
    let out = ctf(&["render", replay.to_str().unwrap(), "-o", tmp("x.gif").to_str().unwrap()]);
    assert!(!out.status.success());
}

#[test]
fn bench_json_reports_throughput() {
    let b = json(&["bench", "--backend", "cpu", "--games", "12", "--max-steps", "60", "--repeats", "1", "--json"]);
    assert!(b["robot_steps_per_s"].as_f64().unwrap() > 0.0);
    assert!(b["games_per_s"].as_f64().unwrap() > 0.0);
    assert_eq!(b["robot_steps"].as_u64().unwrap() % 6, 0);
    assert!(b["robot_steps"].as_u64().unwrap() <= 12 * 60 * 6);
}

#[test]
fn bench_measures_a_list_of_batch_sizes_into_csv_and_a_plot() {
    let (csv, svg) = (tmp("curve.csv"), tmp("curve.svg"));
    let b = json(&[
        "bench",
        "--backend",
        "cpu",
        "--games",
        "2,5",
        "--max-steps",
        "40",
        "--repeats",
        "1",
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
        "--json",
    ]);
    let runs = b["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert_eq!((runs[0]["games"].as_u64(), runs[1]["games"].as_u64()), (Some(2), Some(5)));
    assert!(runs
        .iter()
        .all(|r| r["robot_steps_per_s"].as_f64().unwrap() > 0.0 && r["outcome_hash"].as_str().unwrap().len() == 16));
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 3, "{text}");
    assert!(
        text.starts_with("backend,games,team_size,connections,max_steps,robot_steps,robot_steps_per_s,games_per_s\n")
    );
    let pic = std::fs::read_to_string(&svg).unwrap();
    assert!(pic.starts_with("<svg") && pic.contains("games per batch") && pic.contains("polyline"));
    // the same batch gives the same outcome hash in a list as alone
    let one = json(&["bench", "--backend", "cpu", "--games", "5", "--max-steps", "40", "--repeats", "1", "--json"]);
    assert_eq!(one["outcome_hash"], runs[1]["outcome_hash"]);
}

#[test]
fn bad_input_is_a_clear_error() {
    let cfg = tmp("bad.toml");
    std::fs::write(&cfg, "[game]\nteam_size = 3\nwheel_sped = 0.1\n").unwrap();
    let cfg2 = tmp("range.toml");
    std::fs::write(&cfg2, "[game]\nteam_size = 12\n").unwrap();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["play", "--world", "nope"], "unknown world \"nope\""),
        (vec!["play", "--red", "banana"], "unknown controller \"banana\""),
        (vec!["play", "--red", "random:x"], "seed must be a whole number"),
        (vec!["play", "--games", "0"], "--games must be at least 1"),
        (vec!["play", "--team-size", "9"], "game.team_size = 9 is out of range"),
        (vec!["play", "--config", cfg.to_str().unwrap()], "wheel_sped"),
        (vec!["play", "--config", cfg2.to_str().unwrap()], "game.team_size = 12"),
        (vec!["play", "--backend", "quantum"], "unknown backend"),
        (vec!["play", "--threads", "0", "--backend", "cpu"], "--threads must be at least 1"),
        (vec!["render", "/nonexistent/replay.json", "-o", "x.svg"], "/nonexistent/replay.json"),
        (vec!["bench", "--peers", "/nonexistent"], "/nonexistent: not a peers' folder"),
        // requests beyond the machine: refused with the bytes, never an allocation that aborts
        (
            vec!["play", "--games", "4000000000", "--replay", "x.json", "--replay-games", "all"],
            "a replay of 4000000000 games would need",
        ),
        (vec!["play", "--games", "40", "--replay", "x.json", "--replay-games", "3,40"], "replay game 40"),
        (vec!["bench", "--games", "99999999999"], "--games 99999999999 would need"),
        (vec!["tournament", "--controller", "kb", "--games", "5000000000"], "at most 4294967295 games a controller"),
        (
            vec![
                "tournament",
                "--controller",
                "kb",
                "--games",
                "3000000000",
                "--replay",
                "x.json",
                "--replay-games",
                "all",
            ],
            "a replay of 3000000000 games would need",
        ),
    ];
    for (args, want) in cases {
        let out = ctf(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} succeeded");
        assert!(err.contains(want), "{args:?}: {err}\n(wanted {want:?})");
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    }
    // the config error names the file too
    let err = String::from_utf8_lossy(&ctf(&["play", "--config", cfg.to_str().unwrap()]).stderr).to_string();
    assert!(err.contains("bad.toml"), "{err}");
}

#[test]
fn play_in_chunks_gives_one_batchs_totals_and_hash() {
    // more games than a chunk holds stream (CTF_CHUNK_GAMES forces small chunks): the same totals,
    // median and state hash as one batch, on both pinned sets
    for (args, hash) in [
        (
            vec!["--world", "07", "--red", "kb", "--green", "random:3", "--games", "50", "--seed", "11"],
            "663aa0d34a050994",
        ),
        (
            vec![
                "--world",
                "eval",
                "--red",
                "random:5",
                "--green",
                "kb",
                "--team-size",
                "5",
                "--games",
                "50",
                "--seed",
                "12",
            ],
            "31a2f2e77ab4cfb1",
        ),
    ] {
        let run = |chunk: Option<&str>| -> Value {
            let a = [&["play"][..], &args, &["--backend", "cpu", "--json"]].concat();
            serde_json::from_slice(&chunked(&a, chunk).stdout).unwrap()
        };
        let whole = run(None);
        assert_eq!(whole["state_hash"], hash);
        assert!(whole.get("chunk_games").is_none(), "one batch");
        for chunk in ["1", "7", "49"] {
            let s = run(Some(chunk));
            assert_eq!(s["chunk_games"], chunk.parse::<u64>().unwrap());
            for k in ["state_hash", "red_wins", "green_wins", "draws", "median_capture_step", "robot_steps", "games"] {
                assert_eq!(s[k], whole[k], "{k}, chunks of {chunk}");
            }
        }
    }
}

/// `args` run with `CTF_CHUNK_GAMES=chunk` (when given); its output.
fn chunked(args: &[&str], chunk: Option<&str>) -> std::process::Output {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_ctf"));
    c.args(args);
    if let Some(n) = chunk {
        c.env("CTF_CHUNK_GAMES", n);
    }
    let o = c.output().unwrap();
    assert!(o.status.success(), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
    o
}

#[test]
fn tournaments_in_batches_give_one_batchs_records_behaviour_and_replay() {
    let dir = tmp_dir("chunked-tournament");
    std::fs::create_dir_all(&dir).unwrap();
    let replay = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let args = |json: bool, file: &str| {
        let mut a: Vec<String> = "tournament --controller kb random:3 idle --vs random:4 --games 30 --backend cpu"
            .split(' ')
            .map(String::from)
            .collect();
        a.extend(["--replay".into(), replay(file), "--replay-games".into(), "0,31,89".into()]);
        if json {
            a.push("--json".into());
        }
        a
    };
    let run = |json: bool, file: &str, chunk: Option<&str>| {
        let a = args(json, file);
        chunked(&a.iter().map(String::as_str).collect::<Vec<_>>(), chunk).stdout
    };
    let whole = run(true, "whole.json", None);
    let v: Value = serde_json::from_slice(&whole).unwrap();
    let records = v["records"].as_array().unwrap();
    assert_eq!(records.len(), 3);
    for r in records {
        let n = r["wins"].as_u64().unwrap() + r["losses"].as_u64().unwrap() + r["draws"].as_u64().unwrap();
        assert_eq!(n, 30, "{r}");
        assert_eq!(r["behaviour"]["games"], 30);
    }
    assert!(records[0]["behaviour"]["capture_steps"].as_array().unwrap().len() == 5, "kb captures");
    let text = run(false, "text.json", None);
    for chunk in ["1", "7", "29"] {
        // byte for byte: records, intervals, behaviour (its sums taken in the games' order) and replay
        assert_eq!(run(true, &format!("{chunk}.json"), Some(chunk)), whole, "chunks of {chunk}");
        assert_eq!(
            std::fs::read(replay(&format!("{chunk}.json"))).unwrap(),
            std::fs::read(replay("whole.json")).unwrap()
        );
        assert_eq!(run(false, "text.json", Some(chunk)), text, "chunks of {chunk}");
    }
}

#[test]
fn a_streamed_play_records_the_replay_one_batch_records() {
    let dir = tmp_dir("chunked-replay");
    std::fs::create_dir_all(&dir).unwrap();
    let file = |n: &str| dir.join(n).to_str().unwrap().to_string();
    let args = |f: &str| -> Vec<String> {
        format!("play --world 07 --red kb --green random:3 --games 50 --seed 11 --backend cpu --replay {f} --replay-games 0,17,49")
            .split(' ')
            .map(String::from)
            .collect()
    };
    let run = |f: &str, chunk: Option<&str>| {
        let a = args(&file(f));
        String::from_utf8(chunked(&a.iter().map(String::as_str).collect::<Vec<_>>(), chunk).stdout).unwrap()
    };
    let whole = run("whole.json", None);
    let streamed = run("streamed.json", Some("7"));
    assert!(streamed.contains("in chunks of 7 games") && streamed.contains("replay of 3 game(s)"), "{streamed}");
    assert!(whole.contains("state_hash 663aa0d34a050994") && streamed.contains("state_hash 663aa0d34a050994"));
    let (a, b) = (std::fs::read(file("whole.json")).unwrap(), std::fs::read(file("streamed.json")).unwrap());
    assert_eq!(a, b, "the same three games recorded");
    let r: Value = serde_json::from_slice(&a).unwrap();
    let numbers: Vec<u64> = r["games"].as_array().unwrap().iter().map(|g| g["game"].as_u64().unwrap()).collect();
    assert_eq!(numbers, [0, 17, 49]);
}

/// The game is part of the contract: old seeds must replay the same games in later versions. This pins
/// one run. If a change to the rules, sensing, tables or setup is intended, update the hash here and say
/// so in the commit and in docs/NUMERICS.md ("Compatibility").
#[test]
fn pinned_run_is_unchanged() {
    let a = json(&[&common::PINNED_PLAY[..], &["--backend", "cpu"]].concat());
    assert_eq!((a["red_wins"].as_u64(), a["green_wins"].as_u64(), a["draws"].as_u64()), (Some(12), Some(3), Some(5)));
    assert_eq!(a["state_hash"], common::PINNED_STATE_HASH);
}
