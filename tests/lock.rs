//! One writer per run directory: a second `ctf evolve`, `--resume`, sweep or merge on a directory that
//! another process is writing is refused at once, naming the directory and the holder, and changes
//! nothing; the first's files are an uninterrupted run's; a holder killed with SIGKILL leaves no stale
//! lock.

mod common;

use common::{assert_same_run, evolve_quick as evolve, ok, snapshot, tmp_dir as tmp};
use ctf_evo::lock::{DirLock, LOCK_FILE};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// `ctf` with `args`, started (not waited for).
fn start(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_ctf")).args(args).stdout(Stdio::null()).stderr(Stdio::piped()).spawn().unwrap()
}

/// The quick evolution's arguments into `out`.
fn evolve_args(out: &Path, extra: &[&str]) -> Vec<String> {
    let quick = common::quick_config();
    let mut a: Vec<String> = ["evolve", "--out", out.to_str().unwrap(), "--config", quick.to_str().unwrap()]
        .iter()
        .map(|s| s.to_string())
        .collect();
    a.extend(common::QUICK_FLAGS.iter().chain(extra).map(|s| s.to_string()));
    a
}

/// Wait until `child` holds the lock of `dir` (its pid in the lock file) while still running.
fn wait_for_holder(child: &mut Child, dir: &Path) {
    let t0 = Instant::now();
    let me = format!("pid {},", child.id());
    while !std::fs::read_to_string(dir.join(LOCK_FILE)).is_ok_and(|t| t.contains(&me)) {
        assert!(child.try_wait().unwrap().is_none(), "the first process ended before it held the lock");
        assert!(t0.elapsed() < Duration::from_secs(60), "the first process never took the lock");
        std::thread::sleep(Duration::from_millis(5));
    }
}

/// A refusal for a held directory: not a success, names the directory and the holder's pid.
fn assert_refused(o: &std::process::Output, dir: &Path, holder: u32) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "a second writer succeeded");
    assert!(err.contains(&format!("{} is in use", dir.display())) && err.contains(&format!("pid {holder},")), "{err}");
}

#[test]
fn a_second_evolve_or_resume_on_a_run_in_progress_is_refused_and_the_first_is_untouched() {
    let (run, alone) = (tmp("race"), tmp("race-alone"));
    ok(&evolve(&alone, &["--generations", "40", "--seed", "3"]));
    let args = evolve_args(&run, &["--generations", "40", "--seed", "3"]);
    let mut first = start(&args.iter().map(String::as_str).collect::<Vec<_>>());
    wait_for_holder(&mut first, &run);
    // a new run with another seed, and a resume, while the first writes
    for extra in [&["--seed", "4"][..], &["--resume"][..]] {
        let o = evolve(&run, extra);
        assert_refused(&o, &run, first.id());
    }
    assert!(first.try_wait().unwrap().is_none(), "the refusals were checked while the first ran");
    assert!(first.wait().unwrap().success());
    assert_same_run(&alone, &run, "the run that held the lock");
    // a run killed with SIGKILL leaves no lock: a resume takes it and ends the run as it would have
    let killed = tmp("race-killed");
    let args = evolve_args(&killed, &["--generations", "40", "--seed", "3"]);
    let mut holder = start(&args.iter().map(String::as_str).collect::<Vec<_>>());
    wait_for_holder(&mut holder, &killed);
    let rows =
        || std::fs::read_to_string(killed.join("generations.csv")).map_or(0, |t| t.lines().count().saturating_sub(1));
    let t0 = Instant::now();
    while rows() < 3 && holder.try_wait().unwrap().is_none() && t0.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(5));
    }
    holder.kill().unwrap();
    holder.wait().unwrap();
    assert!((3..40).contains(&rows()), "the kill landed mid-run ({} generations)", rows());
    ok(&evolve(&killed, &["--generations", "40", "--seed", "3", "--resume"]));
    assert_same_run(&alone, &killed, "killed, then resumed");
    for d in [run, alone, killed] {
        std::fs::remove_dir_all(d).ok();
    }
}

#[test]
fn a_held_sweep_cell_or_merge_output_is_refused_with_nothing_changed() {
    // this test process holds the lock, as another writer would
    let out = tmp("held-sweep");
    let sweep = |extra: &[&str]| {
        let mut a = vec!["sweep", "--seeds", "1", "--mode", "all-in-one", "--pop", "4", "--generations", "1"];
        a.extend(["--max-steps", "100", "--tournament-games", "0", "--quiet", "--backend", "cpu", "--out"]);
        a.push(out.to_str().unwrap());
        a.extend(extra);
        common::ctf(&a)
    };
    let lock = DirLock::create(&out).unwrap();
    assert_refused(&sweep(&[]), &out, std::process::id());
    assert!(!out.join("sweep.json").exists(), "a refused sweep wrote its manifest");
    drop(lock);
    ok(&sweep(&[]));
    let cell =
        out.join("cells").join(std::fs::read_dir(out.join("cells")).unwrap().next().unwrap().unwrap().file_name());
    let before_cell = snapshot(&cell);
    let lock = DirLock::take(&cell).unwrap();
    assert_refused(&sweep(&["--resume"]), &cell, std::process::id());
    drop(lock);
    assert_eq!(snapshot(&cell), before_cell, "a refused cell changed");
    // a merge's output
    let merged = tmp("held-merge");
    let lock = DirLock::create(&merged).unwrap();
    let o = common::ctf(&["sweep", "--merge", out.to_str().unwrap(), "--out", merged.to_str().unwrap()]);
    assert_refused(&o, &merged, std::process::id());
    assert!(!merged.join("summary.csv").exists());
    drop(lock);
    ok(&common::ctf(&["sweep", "--merge", out.to_str().unwrap(), "--out", merged.to_str().unwrap()]));
    for d in [out, merged] {
        std::fs::remove_dir_all(d).ok();
    }
}
