//! Interruptions survived: `ctf evolve` and `ctf sweep` killed with SIGKILL at several points (during
//! generations, during checkpoint writes, during the champion pick, during a sweep's tournaments),
//! resumed each time, end with every file as an uninterrupted run's (the clock column aside); a full disk
//! (a file-size limit) gives a clear error and leaves the last good checkpoint intact.

mod common;

use common::{ok, tmp_dir as tmp, RUN_FILES};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The rows of a `generations.csv` without the clock column (the last).
fn rows(csv: &Path) -> Vec<String> {
    std::fs::read_to_string(csv)
        .unwrap_or_default()
        .lines()
        .map(|l| l.rsplit_once(',').map_or(l, |x| x.0).to_string())
        .collect()
}

/// The arguments of `ctf CMD --out OUT --config QUICK FLAGS… [--resume]` (FLAGS split at spaces).
fn args(cmd: &str, out: &Path, flags: &str, resume: bool) -> Vec<String> {
    let quick = common::quick_config();
    let mut a: Vec<String> = vec![cmd.into(), "--out".into(), out.to_str().unwrap().into()];
    a.extend(["--config".into(), quick.to_str().unwrap().into()]);
    a.extend(flags.split_whitespace().map(str::to_string));
    if resume {
        a.push("--resume".into());
    }
    a
}

const EVOLVE: &str = "--pop 8 --max-steps 150 --generations 12 --checkpoint-every 1 --quiet --backend cpu";

fn evolve_args(out: &Path, resume: bool) -> Vec<String> {
    args("evolve", out, EVOLVE, resume)
}

/// Start `args`, wait until `ready` holds, then SIGKILL it; asserts that the kill landed mid-run (the
/// process still running when `ready` held, and ended by the signal, not by finishing first), so a
/// test of interruptions cannot pass as a test of resuming a finished run.
fn kill_when(args: &[String], ready: impl Fn() -> bool) {
    use std::os::unix::process::ExitStatusExt;
    let mut child =
        Command::new(env!("CARGO_BIN_EXE_ctf")).args(args).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    let t0 = Instant::now();
    while !ready() {
        assert!(child.try_wait().unwrap().is_none(), "{args:?} ended before the point it was to be killed at");
        assert!(t0.elapsed() < Duration::from_secs(60), "{args:?} never reached the point to kill it at");
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap(); // SIGKILL
    let status = child.wait().unwrap();
    assert_eq!(status.signal(), Some(9), "{args:?} finished before the kill landed ({status})");
}

#[test]
fn evolve_killed_again_and_again_resumes_to_the_uninterrupted_files() {
    let (whole, cut) = (tmp("whole"), tmp("killed"));
    let run = |args: Vec<String>| Command::new(env!("CARGO_BIN_EXE_ctf")).args(args).output().unwrap();
    ok(&run(evolve_args(&whole, false)));
    let csv = cut.join("generations.csv");
    let n = |p: &Path| rows(p).len().saturating_sub(1);
    // the first start has no checkpoint; killed at once it leaves a directory that --resume starts over
    kill_when(&evolve_args(&cut, false), || cut.join("config.toml").exists());
    // then killed after 2, 5 and 9 generations (a checkpoint is written every generation, so some kills
    // land inside a write), and once after the last generation's row, while the champion is picked
    for after in [2usize, 5, 9, 12] {
        kill_when(&evolve_args(&cut, true), || n(&csv) >= after);
    }
    ok(&run(evolve_args(&cut, true)));
    assert_eq!(rows(&whole.join("generations.csv")), rows(&csv));
    for f in RUN_FILES {
        assert_eq!(std::fs::read(whole.join(f)).unwrap(), std::fs::read(cut.join(f)).unwrap(), "{f} differs");
    }
    std::fs::remove_dir_all(whole).ok();
    std::fs::remove_dir_all(cut).ok();
}

#[test]
fn a_sweep_killed_during_its_cells_and_its_tournaments_resumes_to_the_same_summary() {
    let (whole, cut) = (tmp("sweep-whole"), tmp("sweep-killed"));
    let flags = "--seeds 1..2 --mode all-in-one --pop 6 --max-steps 100 --generations 6 --tournament-games 200 --quiet --backend cpu";
    let args = |out: &Path, resume: bool| args("sweep", out, flags, resume);
    let run = |a: Vec<String>| Command::new(env!("CARGO_BIN_EXE_ctf")).args(a).output().unwrap();
    ok(&run(args(&whole, false)));
    let cells: Vec<PathBuf> =
        std::fs::read_dir(whole.join("cells")).unwrap().map(|e| e.unwrap().file_name().into()).collect();
    assert_eq!(cells.len(), 2);
    let done = |c: &PathBuf| rows(&cut.join("cells").join(c).join("generations.csv")).len() > 6;
    // killed inside the cells, then once every cell has its last row (the tournaments against kb)
    kill_when(&args(&cut, false), || {
        cells.iter().any(|c| rows(&cut.join("cells").join(c).join("generations.csv")).len() > 3)
    });
    kill_when(&args(&cut, true), || cells.iter().all(done));
    ok(&run(args(&cut, true)));
    assert_eq!(std::fs::read(whole.join("summary.csv")).unwrap(), std::fs::read(cut.join("summary.csv")).unwrap());
    for c in &cells {
        let (a, b) = (whole.join("cells").join(c), cut.join("cells").join(c));
        assert_eq!(rows(&a.join("generations.csv")), rows(&b.join("generations.csv")), "{c:?}");
        for f in RUN_FILES {
            assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap(), "{c:?}: {f} differs");
        }
    }
    std::fs::remove_dir_all(whole).ok();
    std::fs::remove_dir_all(cut).ok();
}

/// A disk that fills up mid-run: a file-size limit (`ulimit -f`, with SIGXFSZ ignored so that the write
/// fails rather than the process being killed; as root a read-only directory would block nothing).
#[test]
fn a_full_disk_is_a_clear_error_and_the_last_checkpoint_survives() {
    let d = tmp("full-disk");
    let mut args = evolve_args(&d, false);
    ok(&Command::new(env!("CARGO_BIN_EXE_ctf")).args(&args).output().unwrap());
    let good = std::fs::read(d.join("checkpoint.json")).unwrap();
    // go on to 20 generations with files limited to a tenth of the checkpoint's size (in 1 KiB blocks)
    let limit = (good.len() / 10 / 1024).max(1);
    let at = args.iter().position(|a| a == "12").unwrap();
    args[at] = "20".into();
    args.push("--resume".into());
    let quoted: Vec<String> = args.iter().map(|a| format!("'{a}'")).collect();
    let script = format!("trap '' XFSZ; ulimit -f {limit}; exec '{}' {}", env!("CARGO_BIN_EXE_ctf"), quoted.join(" "));
    let o = Command::new("bash").args(["-c", &script]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "the run finished despite the limit");
    assert_ne!(o.status.code(), Some(101), "a panic: {err}");
    assert!(
        err.contains("checkpoint.json: cannot write (File too large") && err.contains("the file is unchanged"),
        "{err}"
    );
    // the checkpoint is the last good one, whole, no partial copy is left, and resuming without the
    // limit completes the run
    let ck = std::fs::read(d.join("checkpoint.json")).unwrap();
    assert!(ck == good, "the checkpoint changed (no write of a whole one could succeed under the limit)");
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n.to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
    ok(&Command::new(env!("CARGO_BIN_EXE_ctf")).args(&args).output().unwrap());
    let whole = tmp("full-disk-whole");
    let mut a = evolve_args(&whole, false);
    let at = a.iter().position(|x| x == "12").unwrap();
    a[at] = "20".into();
    ok(&Command::new(env!("CARGO_BIN_EXE_ctf")).args(&a).output().unwrap());
    assert_eq!(rows(&whole.join("generations.csv")), rows(&d.join("generations.csv")));
    for f in RUN_FILES {
        assert_eq!(std::fs::read(whole.join(f)).unwrap(), std::fs::read(d.join(f)).unwrap(), "{f} differs");
    }
    std::fs::remove_dir_all(d).ok();
    std::fs::remove_dir_all(whole).ok();
}
