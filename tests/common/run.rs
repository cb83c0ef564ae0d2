//! Running the `ctf` binary of this build and the scratch paths its tests write to. Compiled into each
//! test crate, so `CARGO_CRATE_NAME` (the test file's name) keeps the suites' paths apart.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The `ctf` binary of this build, run with `args` to its end.
pub fn ctf(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ctf")).args(args).output().unwrap()
}

/// Asserts that a run succeeded, showing its output if it did not, and returns its stdout.
pub fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "failed: {}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// `ctf` with `args`, which must succeed; its stdout.
pub fn run_ok(args: &[&str]) -> String {
    ok(&ctf(args))
}

/// A directory of its own for test `name` (not created; what an earlier run left there is removed).
pub fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ctf-{}-{}-{name}", env!("CARGO_CRATE_NAME"), std::process::id()));
    std::fs::remove_dir_all(&d).ok();
    d
}

/// A path for file `name` in this test crate's scratch directory (created).
pub fn tmp_file(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ctf-{}-{}", env!("CARGO_CRATE_NAME"), std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// The flags of [`evolve_quick`] and [`evolve_small`]: population 8, games of 150 steps, on the CPU,
/// no progress bar.
pub const QUICK_FLAGS: [&str; 7] = ["--pop", "8", "--max-steps", "150", "--quiet", "--backend", "cpu"];

/// A small, quick evolution into `out` with the quick config (tests/quick.toml): population 8,
/// games of 150 steps, on the CPU, no progress bar; `extra` flags after those.
pub fn evolve_quick(out: &Path, extra: &[&str]) -> Output {
    let quick = super::quick_config();
    let mut args = vec!["evolve", "--out", out.to_str().unwrap(), "--config", quick.to_str().unwrap()];
    args.extend_from_slice(&QUICK_FLAGS);
    args.extend_from_slice(extra);
    ctf(&args)
}

/// `ctf evolve` into `out` on the defaults but population 8 and games of 150 steps, on the CPU, no
/// progress bar; `extra` flags after those.
pub fn evolve_small(out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["evolve", "--out", out.to_str().unwrap()];
    args.extend_from_slice(&QUICK_FLAGS);
    args.extend_from_slice(extra);
    ctf(&args)
}

/// A run's generations.csv without the wall-clock `seconds` column.
pub fn csv_without_seconds(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("generations.csv"))
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string() + "\n")
        .collect()
}

/// The files of a run directory that must be byte-identical between two runs of the same config
/// (generations.csv too, its `seconds` column aside: [`csv_without_seconds`]).
pub const RUN_FILES: [&str; 6] =
    ["checkpoint.json", "best.json", "hall.jsonl", "champion.json", "config.toml", "run.json"];

/// Two run directories hold the same run: every file of [`RUN_FILES`], and generations.csv but for
/// the clock.
pub fn assert_same_run(a: &Path, b: &Path, what: &str) {
    assert_eq!(csv_without_seconds(a), csv_without_seconds(b), "{what}: generations.csv differs");
    for f in RUN_FILES {
        assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap(), "{what}: {f} differs");
    }
}
