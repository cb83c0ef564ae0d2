//! Checkpoints and resume: a run continued after fewer generations or a Ctrl-C equals an
//! uninterrupted one, a run stopped before its first checkpoint starts over, and corrupt or mismatched
//! checkpoints are refused with nothing touched.

mod common;

use common::{assert_same_run, csv_without_seconds, ctf, evolve_quick as evolve, ok, tmp_dir as tmp};
use serde_json::Value;
use std::path::Path;
use std::process::Command;

#[test]
fn resume_after_fewer_generations_equals_an_uninterrupted_run() {
    let (a, b) = (tmp("full"), tmp("split"));
    ok(&evolve(&a, &["--generations", "6", "--checkpoint-every", "2"]));
    ok(&evolve(&b, &["--generations", "3", "--checkpoint-every", "2"]));
    assert_eq!(std::fs::read_to_string(b.join("generations.csv")).unwrap().lines().count(), 4);
    ok(&evolve(&b, &["--generations", "6", "--checkpoint-every", "2", "--resume"]));
    assert_eq!(csv_without_seconds(&a), csv_without_seconds(&b));
    for f in ["checkpoint.json", "best.json", "config.toml", "hall.jsonl", "champion.json", "run.json"] {
        assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap(), "{f} differs");
    }
    for f in ["training.png", "training.svg", "run.json"] {
        assert!(a.join(f).exists(), "{f} missing");
    }
    // a 1-thread run gives the same generations and files
    let c = tmp("one-thread");
    ok(&evolve(&c, &["--generations", "6", "--checkpoint-every", "2", "--threads", "1"]));
    assert_eq!(csv_without_seconds(&a), csv_without_seconds(&c));
    for f in ["checkpoint.json", "best.json", "config.toml", "hall.jsonl", "champion.json"] {
        assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(c.join(f)).unwrap(), "{f} differs on one thread");
    }
    // best.json is a genome that play and tournament take, config.toml a config that loads
    let best = a.join("best.json");
    ok(&ctf(&["play", "--red", best.to_str().unwrap(), "--games", "2", "--max-steps", "50", "--backend", "cpu"]));
    ok(&ctf(&["play", "--config", a.join("config.toml").to_str().unwrap(), "--games", "1", "--backend", "cpu"]));
    for d in [a, b, c] {
        std::fs::remove_dir_all(d).ok();
    }
}

#[test]
fn a_run_with_recurrent_pairs_and_roles_resumes_identically() {
    // the networks with hidden state and the role input: their genomes in the checkpoint, the run's own
    // config on resume
    let (a, b) = (tmp("rec-full"), tmp("rec-split"));
    let cfg = a.with_extension("toml");
    std::fs::write(&cfg, "[coevolution]\nnetwork = \"recurrent\"\nhidden_rate = 0.5\nrole_rate = 0.3\n").unwrap();
    let with =
        |gens: &'static str| vec!["--generations", gens, "--checkpoint-every", "2", "--config", cfg.to_str().unwrap()];
    ok(&common::evolve_small(&a, &with("6")));
    ok(&common::evolve_small(&b, &with("3")));
    ok(&common::evolve_small(&b, &["--generations", "6", "--resume"]));
    assert_eq!(csv_without_seconds(&a), csv_without_seconds(&b));
    for f in ["checkpoint.json", "best.json", "config.toml", "hall.jsonl", "champion.json"] {
        assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap(), "{f} differs");
    }
    let hall = std::fs::read_to_string(a.join("hall.jsonl")).unwrap();
    let hidden = |l: &str| serde_json::from_str::<Value>(l).unwrap()["genome"]["hidden"].as_u64().unwrap();
    assert!(hall.lines().any(|l| hidden(l) >= 2), "the run evolved hidden pairs");
    let checkpoint: Value = serde_json::from_slice(&std::fs::read(a.join("checkpoint.json")).unwrap()).unwrap();
    let population = checkpoint["population"].as_array().unwrap();
    assert!(population.iter().any(|g| g["version"] == 2), "the run evolved role connections (genome version 2)");
    for d in [a, b] {
        std::fs::remove_dir_all(d).ok();
    }
    std::fs::remove_file(cfg).ok();
}

#[test]
fn ctrl_c_checkpoints_and_resume_continues_identically() {
    let (a, b) = (tmp("int-full"), tmp("int-split"));
    ok(&evolve(&a, &["--generations", "300", "--checkpoint-every", "100"]));
    let mut args = vec![
        "evolve".to_string(),
        "--out".into(),
        b.to_str().unwrap().into(),
        "--generations".into(),
        "300".into(),
        "--checkpoint-every".into(),
        "100".into(),
    ];
    args.extend(common::QUICK_FLAGS.iter().map(|s| s.to_string()));
    args.extend(["--config".to_string(), common::quick_config().to_str().unwrap().to_string()]);
    let child = Command::new(env!("CARGO_BIN_EXE_ctf"))
        .args(&args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let csv = b.join("generations.csv");
    let t0 = std::time::Instant::now();
    while std::fs::read_to_string(&csv).map_or(0, |t| t.lines().count()) < 3 && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    let out = child.wait_with_output().unwrap();
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count() - 1;
    // interrupted: it said so, exited 130, and left a checkpoint at the last generation it finished
    assert!(rows < 300, "the run finished before the interrupt reached it");
    assert_eq!(out.status.code(), Some(130), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--resume"));
    let ck: Value = serde_json::from_str(&std::fs::read_to_string(b.join("checkpoint.json")).unwrap()).unwrap();
    assert_eq!(ck["generation"].as_u64().unwrap() as usize, rows);
    ok(&evolve(&b, &["--generations", "300", "--checkpoint-every", "100", "--resume"]));
    assert_same_run(&a, &b, "interrupted and resumed");
    std::fs::remove_dir_all(a).ok();
    std::fs::remove_dir_all(b).ok();
}

#[test]
fn corrupt_or_mismatched_checkpoints_are_refused_and_nothing_is_touched() {
    let d = tmp("guard");
    ok(&evolve(&d, &["--generations", "2"]));
    let snapshot = |d: &Path| -> Vec<(String, Vec<u8>)> {
        ["generations.csv", "best.json", "checkpoint.json", "config.toml", "training.png"]
            .iter()
            .map(|f| (f.to_string(), std::fs::read(d.join(f)).unwrap()))
            .collect()
    };
    // another seed: the checkpoint belongs to a different run
    let before = snapshot(&d);
    let o = evolve(&d, &["--generations", "4", "--resume", "--seed", "9"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("evolve.seed = 1 in the checkpoint, 9 now"), "{err}");
    assert_eq!(snapshot(&d), before);
    // starting again over an existing run is refused
    let o = evolve(&d, &["--generations", "4"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("--resume"));
    assert_eq!(snapshot(&d), before);
    // a corrupt checkpoint
    let ck = d.join("checkpoint.json");
    let good = std::fs::read(&ck).unwrap();
    std::fs::write(&ck, &good[..good.len() / 2]).unwrap();
    let before = snapshot(&d);
    let o = evolve(&d, &["--generations", "4", "--resume"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("checkpoint.json") && err.contains("corrupt"), "{err}");
    assert_eq!(snapshot(&d), before);
    // valid JSON with a value out of range: the best's world (the run already finished, so nothing would
    // replace it before the final files)
    let mut v: serde_json::Value = serde_json::from_slice(&good).unwrap();
    v["best"]["world"] = serde_json::json!(99);
    std::fs::write(&ck, serde_json::to_vec(&v).unwrap()).unwrap();
    let before = snapshot(&d);
    let o = evolve(&d, &["--generations", "2", "--resume"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("checkpoint.json: corrupt checkpoint: best from generation") && err.contains("world 99"),
        "{err}"
    );
    assert_eq!(snapshot(&d), before);
    // no checkpoint at all
    let o = evolve(&tmp("nothing-here"), &["--resume"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("no checkpoint"));
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn a_run_stopped_before_its_first_checkpoint_resumes_by_starting_over() {
    let whole = tmp("whole");
    ok(&evolve(&whole, &["--generations", "3", "--checkpoint-every", "10"]));
    // as a kill -9 before generation 10 leaves it: the rows so far and the config, no checkpoint
    let d = tmp("early-kill");
    std::fs::create_dir_all(&d).unwrap();
    let csv = std::fs::read_to_string(whole.join("generations.csv")).unwrap();
    let two_rows: String = csv.lines().take(3).map(|l| format!("{l}\n")).collect();
    std::fs::write(d.join("generations.csv"), &two_rows).unwrap();
    std::fs::copy(whole.join("config.toml"), d.join("config.toml")).unwrap();
    // another seed is not this run: refused, nothing touched
    let o = evolve(&d, &["--generations", "3", "--checkpoint-every", "10", "--resume", "--seed", "9"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("config.toml") && err.contains("evolve.seed = 1 then, 9 now"), "{err}");
    assert_eq!(std::fs::read_to_string(d.join("generations.csv")).unwrap(), two_rows);
    assert!(!d.join("checkpoint.json").exists());
    // the same run starts over and ends as the uninterrupted one
    ok(&evolve(&d, &["--generations", "3", "--checkpoint-every", "10", "--resume"]));
    assert_eq!(csv_without_seconds(&d), csv_without_seconds(&whole));
    for f in ["best.json", "checkpoint.json", "champion.json"] {
        assert_eq!(std::fs::read(d.join(f)).unwrap(), std::fs::read(whole.join(f)).unwrap(), "{f} differs");
    }
    std::fs::remove_dir_all(whole).ok();
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn resume_continues_the_runs_own_config_and_refuses_a_flag_that_contradicts_it() {
    // a run on other values than the defaults (and no quick config), continued with --generations alone
    let (d, whole) = (tmp("own-config"), tmp("own-config-whole"));
    let small = ["--pop", "12", "--max-steps", "120", "--seed", "3", "--quiet", "--backend", "cpu"];
    let run = |dir: &Path, extra: &[&str]| {
        let mut a = vec!["evolve", "--out", dir.to_str().unwrap()];
        a.extend(extra);
        ctf(&a)
    };
    ok(&run(&whole, &[&small[..], &["--generations", "4"]].concat()));
    ok(&run(&d, &[&small[..], &["--generations", "2"]].concat()));
    ok(&run(&d, &["--resume", "--generations", "4", "--quiet", "--backend", "cpu"]));
    assert_same_run(&d, &whole, "resumed on its own config");
    // a flag that differs from the run's is refused naming the key and both values, nothing changed
    let before = std::fs::read(d.join("checkpoint.json")).unwrap();
    let o = run(&d, &["--resume", "--generations", "6", "--pop", "20", "--quiet"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("evolve.population = 12 in the checkpoint, 20 now"), "{err}");
    assert_eq!(std::fs::read(d.join("checkpoint.json")).unwrap(), before);
    // the same value as the run's is no contradiction
    ok(&run(&d, &["--resume", "--generations", "5", "--pop", "12", "--quiet", "--backend", "cpu"]));
    std::fs::remove_dir_all(d).ok();
    std::fs::remove_dir_all(whole).ok();
}
