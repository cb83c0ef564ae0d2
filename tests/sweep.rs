//! `ctf sweep` end to end: every cell is the evolution `ctf evolve` would run alone, the summary,
//! resume after Ctrl-C, shards and merge, and bad input refused before any work.

mod common;

use common::{assert_same_run, csv_without_seconds, ctf, ok, tmp_dir as tmp};
use std::path::Path;
use std::process::{Command, Output};

/// 2 seeds × 2 modes × 2 populations, small and quick.
const SMALL: &[&str] = &[
    "--seeds",
    "1..2",
    "--mode",
    "incremental,all-in-one",
    "--pop",
    "4,6",
    "--max-steps",
    "80",
    "--tournament-games",
    "8",
    "--quiet",
    "--backend",
    "cpu",
];

fn sweep(out: &Path, extra: &[&str]) -> Output {
    let quick = common::quick_config();
    let mut args = vec!["sweep", "--out", out.to_str().unwrap(), "--config", quick.to_str().unwrap()];
    args.extend_from_slice(SMALL);
    args.extend_from_slice(extra);
    ctf(&args)
}

const CELLS: [&str; 8] = [
    "incremental-p4-t3-s1",
    "incremental-p4-t3-s2",
    "incremental-p6-t3-s1",
    "incremental-p6-t3-s2",
    "all-in-one-p4-t3-s1",
    "all-in-one-p4-t3-s2",
    "all-in-one-p6-t3-s1",
    "all-in-one-p6-t3-s2",
];

#[test]
fn every_cell_is_the_run_evolve_would_make_and_the_summary_has_them_all() {
    let d = tmp("whole");
    ok(&sweep(&d, &["--generations", "4"]));
    let summary = std::fs::read_to_string(d.join("summary.csv")).unwrap();
    let rows: Vec<&str> = summary.lines().collect();
    assert_eq!(rows.len(), 9, "{summary}");
    assert!(rows[0].starts_with("cell,mode,population,team_size,seed,generations,final_best"));
    for (row, name) in rows[1..].iter().zip(CELLS) {
        assert!(row.starts_with(&format!("{name},")), "{row}");
        let f: Vec<&str> = row.split(',').collect();
        assert_eq!(f[5], "4", "generations of {name}");
        let (w, l, dr): (u32, u32, u32) = (f[11].parse().unwrap(), f[12].parse().unwrap(), f[13].parse().unwrap());
        assert_eq!((f[10], w + l + dr), ("8", 8), "tournament of {name}");
    }
    assert!(d.join("summary.png").exists() && d.join("sweep.json").exists());
    // two cells against `ctf evolve` alone: the same generations (but the seconds), best genome, checkpoint and champion
    for (mode, pop, seed) in [("incremental", "6", "2"), ("all-in-one", "4", "1")] {
        let alone = tmp(&format!("alone-{mode}-{pop}-{seed}"));
        ok(&ctf(&[
            "evolve",
            "--out",
            alone.to_str().unwrap(),
            "--mode",
            mode,
            "--pop",
            pop,
            "--seed",
            seed,
            "--generations",
            "4",
            "--max-steps",
            "80",
            "--quiet",
            "--backend",
            "cpu",
            "--config",
            common::quick_config().to_str().unwrap(),
        ]));
        let cell = d.join("cells").join(format!("{mode}-p{pop}-t3-s{seed}"));
        assert_eq!(csv_without_seconds(&cell), csv_without_seconds(&alone), "{mode} p{pop} s{seed}");
        for f in ["best.json", "checkpoint.json", "champion.json", "hall.jsonl"] {
            assert_eq!(
                std::fs::read(cell.join(f)).unwrap(),
                std::fs::read(alone.join(f)).unwrap(),
                "{f} of {mode} p{pop} s{seed}"
            );
        }
        std::fs::remove_dir_all(alone).ok();
    }
    // a sweep over an existing one is refused and leaves it alone
    let before = std::fs::read(d.join("summary.csv")).unwrap();
    let o = sweep(&d, &["--generations", "4"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("--resume"));
    // resuming a finished sweep plays nothing new and gives the same summary
    ok(&sweep(&d, &["--generations", "4", "--resume"]));
    assert_eq!(std::fs::read(d.join("summary.csv")).unwrap(), before);
    // resuming with other axes is refused, naming what differs
    let o = sweep(&d, &["--generations", "5", "--resume"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("axes.generations = 4 in the directory, 5 now"), "{err}");
    assert_eq!(std::fs::read(d.join("summary.csv")).unwrap(), before);
    // a manifest written before a config key existed: one whose default has not changed since (the role
    // input's) resumes; one whose older value differs from today's default (the generated mazes, 0
    // before they were made the default) is refused naming it, the files left as they were
    let manifest = d.join("sweep.json");
    let mut m: serde_json::Value = serde_json::from_slice(&std::fs::read(&manifest).unwrap()).unwrap();
    m["sweep"]["base"]["coevolution"].as_object_mut().unwrap().remove("role_rate");
    m["fingerprint"] = "0123456789abcdef".into(); // what that version computed from its own keys
    std::fs::write(&manifest, serde_json::to_string_pretty(&m).unwrap()).unwrap();
    ok(&sweep(&d, &["--generations", "4", "--resume"]));
    assert_eq!(std::fs::read(d.join("summary.csv")).unwrap(), before);
    m["sweep"]["base"]["coevolution"].as_object_mut().unwrap().remove("generated_mazes");
    let older = serde_json::to_string_pretty(&m).unwrap();
    std::fs::write(&manifest, &older).unwrap();
    let o = sweep(&d, &["--generations", "4", "--resume"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && err.contains("base.coevolution.generated_mazes = 0 in the directory, 8 now"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&manifest).unwrap(), older);
    assert_eq!(std::fs::read(d.join("summary.csv")).unwrap(), before);
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn ctrl_c_checkpoints_every_cell_and_resume_ends_as_an_uninterrupted_sweep() {
    let (a, b) = (tmp("int-full"), tmp("int-split"));
    ok(&sweep(&a, &["--generations", "150"]));
    let quick = common::quick_config();
    let mut args: Vec<String> =
        ["sweep", "--out", b.to_str().unwrap(), "--generations", "150", "--config", quick.to_str().unwrap()]
            .iter()
            .map(|s| s.to_string())
            .collect();
    args.extend(SMALL.iter().map(|s| s.to_string()));
    let child = Command::new(env!("CARGO_BIN_EXE_ctf"))
        .args(&args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let csv = b.join("cells").join(CELLS[7]).join("generations.csv");
    let t0 = std::time::Instant::now();
    while std::fs::read_to_string(&csv).map_or(0, |t| t.lines().count()) < 4 && t0.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("--resume"));
    assert!(!b.join("summary.csv").exists(), "an interrupted sweep wrote a summary");
    let rows = std::fs::read_to_string(&csv).unwrap().lines().count() - 1;
    assert!(rows < 150, "the sweep finished before the interrupt reached it");
    ok(&sweep(&b, &["--generations", "150", "--resume"]));
    assert_eq!(std::fs::read(a.join("summary.csv")).unwrap(), std::fs::read(b.join("summary.csv")).unwrap());
    for c in CELLS {
        let (x, y) = (a.join("cells").join(c), b.join("cells").join(c));
        assert_same_run(&x, &y, c);
    }
    std::fs::remove_dir_all(a).ok();
    std::fs::remove_dir_all(b).ok();
}

#[test]
fn shards_cover_the_sweep_and_merge_to_its_summary() {
    let (whole, s1, s2, s3, merged) = (tmp("sh-whole"), tmp("sh-1"), tmp("sh-2"), tmp("sh-3"), tmp("sh-merged"));
    ok(&sweep(&whole, &["--generations", "3"]));
    for (k, d) in [(1, &s1), (2, &s2), (3, &s3)] {
        ok(&sweep(d, &["--generations", "3", "--shard", &format!("{k}/3")]));
    }
    let listed = ok(&ctf(&[
        "sweep",
        "--seeds",
        "1..2",
        "--mode",
        "incremental,all-in-one",
        "--pop",
        "4,6",
        "--shard",
        "2/3",
        "--list",
    ]));
    assert_eq!(listed.lines().collect::<Vec<_>>(), vec![CELLS[1], CELLS[4], CELLS[7]]);
    // one shard missing: merged so far, but an error that names the missing cells
    let o = ctf(&["sweep", "--out", merged.to_str().unwrap(), "--merge", s1.to_str().unwrap(), s3.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains(CELLS[4]), "{}", String::from_utf8_lossy(&o.stderr));
    ok(&ctf(&[
        "sweep",
        "--out",
        merged.to_str().unwrap(),
        "--merge",
        s3.to_str().unwrap(),
        s1.to_str().unwrap(),
        s2.to_str().unwrap(),
    ]));
    assert_eq!(
        std::fs::read_to_string(merged.join("summary.csv")).unwrap(),
        std::fs::read_to_string(whole.join("summary.csv")).unwrap()
    );
    assert!(merged.join("summary.png").exists());
    // a shard whose summary.csv is corrupt is refused naming the file and line, the merged files untouched
    let bytes = |d: &Path| -> Vec<Vec<u8>> {
        ["summary.csv", "summary.png", "sweep.json"]
            .iter()
            .map(|f| std::fs::read(d.join(f)).unwrap_or_default())
            .collect()
    };
    let before = bytes(&merged);
    let good = std::fs::read_to_string(s2.join("summary.csv")).unwrap();
    // an unclosed quote, then a population that is not a number
    for (bad, want) in [("\"", "sh-2"), ("x", "malformed row")] {
        std::fs::write(s2.join("summary.csv"), good.replacen(",all-in-one,", &format!(",all-in-one,{bad}"), 1))
            .unwrap();
        let shards = [s3.to_str().unwrap(), s1.to_str().unwrap(), s2.to_str().unwrap()];
        let o = ctf(&[&["sweep", "--out", merged.to_str().unwrap(), "--merge"][..], &shards].concat());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains("summary.csv") && err.contains(want), "{err}");
        assert_eq!(bytes(&merged), before);
    }
    std::fs::write(s2.join("summary.csv"), good).unwrap();
    // the same shard twice is refused
    let o = ctf(&["sweep", "--out", merged.to_str().unwrap(), "--merge", s1.to_str().unwrap(), s1.to_str().unwrap()]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("also in another shard"));
    for d in [whole, s1, s2, s3, merged] {
        std::fs::remove_dir_all(d).ok();
    }
}

#[test]
fn cells_of_different_team_sizes_each_play_their_own_game() {
    let d = tmp("teams");
    ok(&ctf(&[
        "sweep",
        "--out",
        d.to_str().unwrap(),
        "--seeds",
        "1",
        "--mode",
        "all-in-one",
        "--pop",
        "4",
        "--team-sizes",
        "1,3",
        "--generations",
        "3",
        "--max-steps",
        "80",
        "--tournament-games",
        "4",
        "--quiet",
        "--backend",
        "cpu",
        "--config",
        common::quick_config().to_str().unwrap(),
    ]));
    for k in ["1", "3"] {
        let alone = tmp(&format!("teams-alone-{k}"));
        ok(&ctf(&[
            "evolve",
            "--out",
            alone.to_str().unwrap(),
            "--mode",
            "all-in-one",
            "--pop",
            "4",
            "--team-size",
            k,
            "--generations",
            "3",
            "--max-steps",
            "80",
            "--quiet",
            "--backend",
            "cpu",
            "--config",
            common::quick_config().to_str().unwrap(),
        ]));
        let cell = d.join("cells").join(format!("all-in-one-p4-t{k}-s1"));
        assert_eq!(csv_without_seconds(&cell), csv_without_seconds(&alone), "team size {k}");
        assert_eq!(
            std::fs::read(cell.join("checkpoint.json")).unwrap(),
            std::fs::read(alone.join("checkpoint.json")).unwrap(),
            "team size {k}"
        );
        std::fs::remove_dir_all(alone).ok();
    }
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn the_example_sweep_file_loads() {
    let f = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/sweep-example.toml");
    let cells = ok(&ctf(&["sweep", f, "--list"]));
    assert_eq!(cells.lines().count(), 8, "{cells}");
    assert!(cells.starts_with("incremental-p40-t3-s1\n"));
}

#[test]
fn bad_sweeps_are_clear_errors_before_any_work() {
    let d = tmp("bad");
    std::fs::create_dir_all(&d).unwrap();
    let cases: Vec<(&str, &str)> = vec![
        ("[sweep]\nseeds = [1]\npopulation = [40]\n", "unknown field `population`"),
        ("[sweep]\nseeds = [1]\npopulations = [40, 41]\n", ":3: sweep.populations: cell incremental-p41-t3-s1"),
        ("[sweep]\nmodes = [\"incremental\", \"sideways\"]\n", ":2: sweep.modes"),
        ("[sweep]\nseeds = \"5..1\"\n", ":2: sweep.seeds"),
        ("[sweep]\nteam_sizes = [3, 9]\n", ":2: sweep.team_sizes"),
        ("[sweep]\ngenerations = 0\n", ":2: sweep.generations"),
        ("[game]\nteam_size = 3\nwheel_sped = 1\n", "line 3"),
        ("[sweep\n", "sweep.toml"),
    ];
    for (text, want) in cases {
        let f = d.join("sweep.toml");
        std::fs::write(&f, text).unwrap();
        let out = d.join("out");
        let o = ctf(&["sweep", f.to_str().unwrap(), "--out", out.to_str().unwrap(), "--backend", "cpu", "--quiet"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "accepted {text:?}");
        assert!(err.contains(want), "{text:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.exists(), "{text:?} left files behind");
    }
    for (args, want) in [
        (vec!["--shard", "4/3"], "--shard \"4/3\""),
        (vec!["--pop", "1000000"], "GB"),
        (vec!["--resume"], "no sweep to resume"),
        (vec!["--seeds", "x"], "seeds \"x\""),
    ] {
        let out = d.join("out2");
        let mut all =
            vec!["sweep", "--out", out.to_str().unwrap(), "--generations", "1", "--backend", "cpu", "--quiet"];
        all.extend(args);
        let o = ctf(&all);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(want), "{want}: {err}");
        assert!(!out.join("cells").exists());
    }
    std::fs::remove_dir_all(d).ok();
}
