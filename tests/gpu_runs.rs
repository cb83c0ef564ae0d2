//! Whole commands on the GPU backend: `ctf play`, `ctf evolve` and `ctf sweep` give the same files as
//! on the CPU, and a GPU that fails mid-run leaves the last checkpoint, from which the run resumes.
//! Without an adapter these tests skip loudly; with `CTF_REQUIRE_GPU=1` they fail instead.

mod common;

use common::{ctf, gpu};

#[test]
fn play_and_evolve_give_the_same_files_on_both_backends() {
    if gpu().is_none() {
        return;
    }
    // the pinned run of tests/cli.rs, on the GPU, as on a headless machine (no XDG_RUNTIME_DIR)
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ctf"))
        .args([&common::PINNED_PLAY[..], &["--backend", "gpu"]].concat())
        .env_remove("XDG_RUNTIME_DIR")
        .env_remove("NODEVICE_SELECT")
        .env_remove("MESA_VK_DEVICE_SELECT")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    // nothing on stderr but which backend plays (Mesa's device-select layer is off: it printed
    // "error: XDG_RUNTIME_DIR is invalid" twice)
    assert!(err.lines().all(|l| l.starts_with("backend: gpu: ")), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["state_hash"], common::PINNED_STATE_HASH);
    assert!(v["backend"].as_str().unwrap().starts_with("gpu: "));
    // a whole coevolution run of 12 generations: the same rows (but the clock: progress and diversity
    // columns included), best genome, hall of fame and champion
    let base = std::env::temp_dir().join(format!("ctf-gpu-evolve-{}", std::process::id()));
    let mut csv = Vec::new();
    let mut best = Vec::new();
    for b in ["cpu", "gpu"] {
        let dir = base.join(b);
        std::fs::remove_dir_all(&dir).ok();
        let quick = common::quick_config();
        let out = ctf(&[
            "evolve",
            "--generations",
            "12",
            "--pop",
            "12",
            "--max-steps",
            "250",
            "--quiet",
            "--backend",
            b,
            "--config",
            quick.to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{b}: {}", String::from_utf8_lossy(&out.stderr));
        let text = std::fs::read_to_string(dir.join("generations.csv")).unwrap();
        csv.push(text.lines().map(|l| l.rsplit_once(',').unwrap().0.to_string()).collect::<Vec<_>>());
        best.push((
            std::fs::read(dir.join("best.json")).unwrap(),
            std::fs::read(dir.join("champion.json")).unwrap(),
            std::fs::read(dir.join("hall.jsonl")).unwrap(),
        ));
    }
    assert_eq!(csv[0].len(), 13);
    assert_eq!(csv[0], csv[1], "generations.csv differs between cpu and gpu");
    assert_eq!(best[0].0, best[1].0, "best.json differs between cpu and gpu");
    assert_eq!(best[0].1, best[1].1, "champion.json (the panel's pick) differs between cpu and gpu");
    assert_eq!(best[0].2, best[1].2, "hall.jsonl differs between cpu and gpu");
    std::fs::remove_dir_all(&base).ok();
}

#[test]
fn a_sweep_gives_the_same_summary_on_both_backends() {
    if gpu().is_none() {
        return;
    }
    // 2 seeds × 2 modes × 2 populations, all cells' games in shared GPU batches
    let base = std::env::temp_dir().join(format!("ctf-gpu-sweep-{}", std::process::id()));
    let mut summaries = Vec::new();
    for b in ["cpu", "gpu"] {
        let dir = base.join(b);
        std::fs::remove_dir_all(&dir).ok();
        let out = ctf(&[
            "sweep",
            "--seeds",
            "1..2",
            "--mode",
            "incremental,all-in-one",
            "--pop",
            "4,8",
            "--generations",
            "4",
            "--max-steps",
            "120",
            "--tournament-games",
            "16",
            "--quiet",
            "--backend",
            b,
            "--config",
            common::quick_config().to_str().unwrap(),
            "--out",
            dir.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{b}: {}", String::from_utf8_lossy(&out.stderr));
        summaries.push(std::fs::read_to_string(dir.join("summary.csv")).unwrap());
    }
    assert_eq!(summaries[0].lines().count(), 9);
    assert_eq!(summaries[0], summaries[1], "summary.csv differs between cpu and gpu");
    std::fs::remove_dir_all(&base).ok();
}

#[test]
fn a_gpu_failure_keeps_the_last_checkpoint_and_resume_continues() {
    if gpu().is_none() {
        return;
    }
    let base = std::env::temp_dir().join(format!("ctf-gpu-fault-{}", std::process::id()));
    std::fs::remove_dir_all(&base).ok();
    let (whole, faulty) = (base.join("whole"), base.join("faulty"));
    let run = |dir: &std::path::Path, gens: &str, backend: &str, resume: bool, limit: Option<&str>| {
        let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_ctf"));
        c.args([
            "evolve",
            "--pop",
            "8",
            "--max-steps",
            "150",
            "--quiet",
            "--checkpoint-every",
            "2",
            "--generations",
            gens,
            "--backend",
            backend,
            "--out",
            dir.to_str().unwrap(),
        ]);
        c.args(["--config", common::quick_config().to_str().unwrap()]);
        if resume {
            c.arg("--resume");
        }
        if let Some(l) = limit {
            c.env("CTF_GPU_MAX_BINDING", l);
        }
        c.output().unwrap()
    };
    assert!(run(&whole, "8", "cpu", false, None).status.success());
    assert!(run(&faulty, "4", "cpu", false, None).status.success());
    use common::snapshot;
    let before = snapshot(&faulty);
    // a device that cannot bind even one game's arrays (100 bytes; a game of 3 v 3 has 240 of robots): a
    // clear error, nothing written as if complete
    let out = run(&faulty, "8", "gpu", true, Some("100"));
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("binds"), "{err}");
    let after = snapshot(&faulty);
    let changed: Vec<_> = after.iter().filter(|f| !before.contains(f)).map(|f| f.0.clone()).collect();
    assert!(changed.is_empty() && after.len() == before.len(), "files of the run changed: {changed:?}");
    // resumed on a working GPU, the run ends as the uninterrupted CPU run did
    assert!(run(&faulty, "8", "gpu", true, None).status.success());
    let strip = |d: &std::path::Path| {
        std::fs::read_to_string(d.join("generations.csv"))
            .unwrap()
            .lines()
            .map(|l| l.rsplit_once(',').unwrap().0.to_string())
            .collect::<Vec<_>>()
    };
    assert_eq!(strip(&whole), strip(&faulty));
    for f in ["best.json", "checkpoint.json", "hall.jsonl", "champion.json"] {
        assert_eq!(std::fs::read(whole.join(f)).unwrap(), std::fs::read(faulty.join(f)).unwrap(), "{f} differs");
    }
    std::fs::remove_dir_all(&base).ok();
}
