//! Evolution end to end: pairing into reciprocal pairs, selection, determinism, checkpoints and resume
//! (by generations and by Ctrl-C), refusal of corrupt or mismatched checkpoints, the run's files, the
//! tournament, and bad input refused before any work.

mod common;

use common::{ctf, ok, tmp_dir as tmp};
use ctf_evo::backend::cpu::CpuBackend;
use ctf_evo::config::Config;
use ctf_evo::evolve::Evolution;
use ctf_evo::game::Controller;
use ctf_evo::world;
use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};
use std::sync::Arc;

/// A small, quick evolution: population 8, games of 150 steps.
const SMALL: &[&str] = &["--pop", "8", "--max-steps", "150", "--quiet", "--backend", "cpu"];

fn evolve(out: &Path, extra: &[&str]) -> Output {
    let quick = common::quick_config();
    let mut args = vec!["evolve", "--out", out.to_str().unwrap(), "--config", quick.to_str().unwrap()];
    args.extend_from_slice(SMALL);
    args.extend_from_slice(extra);
    ctf(&args)
}

/// generations.csv without the wall-clock `seconds` column.
fn csv_without_seconds(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("generations.csv"))
        .unwrap()
        .lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string() + "\n")
        .collect()
}

/// A small paper-method run (the tests of the paper's pairing and kb-validated champion).
fn small_cfg() -> Config {
    let mut cfg = Config::default();
    cfg.evolve.method = ctf_evo::config::Method::Paper;
    cfg.evolve.population = 10;
    cfg.game.max_steps = 150;
    cfg
}

#[test]
fn pairs_are_reciprocal_and_cover_everyone_once() {
    let e = Evolution::new(&small_cfg().validated().unwrap(), world::training_worlds()).unwrap();
    let (specs, who) = e.pairing();
    assert_eq!(specs.len(), 10);
    let mut seen = [0; 10];
    for p in 0..5 {
        let (a, b) = (&specs[2 * p], &specs[2 * p + 1]);
        assert_eq!(a.start_seed, b.start_seed, "a reciprocal pair shares its start");
        assert_eq!(who[2 * p], (who[2 * p + 1].1, who[2 * p + 1].0), "colours swapped");
        let (Controller::Net(ar), Controller::Net(ag), Controller::Net(br), Controller::Net(bg)) =
            (&a.red, &a.green, &b.red, &b.green)
        else {
            panic!("nets")
        };
        assert!(Arc::ptr_eq(ar, bg) && Arc::ptr_eq(ag, br));
        seen[who[2 * p].0] += 1;
        seen[who[2 * p].1] += 1;
    }
    assert_eq!(seen, [1; 10], "each individual plays exactly one pair");
}

#[test]
fn the_paper_method_scores_each_individual_from_its_own_team() {
    use ctf_evo::game::{Outcome, DRAW, GREEN_WINS, RED_WINS};
    let e = Evolution::new(&small_cfg().validated().unwrap(), world::training_worlds()).unwrap();
    let (specs, who) = e.pairing();
    // individual 3 wins both its games, as red and as green, its team driving 6 units from the start;
    // every other game is a draw in which both teams stayed within 1 unit
    let outcomes: Vec<Outcome> = who
        .iter()
        .map(|&(red, green)| {
            let won = [red == 3, green == 3];
            Outcome {
                outcome: if won[0] {
                    RED_WINS
                } else if won[1] {
                    GREEN_WINS
                } else {
                    DRAW
                },
                step: 100,
                capture_step: if won[0] || won[1] { 100 } else { 0 },
                flags: 0,
                best_d2: won.map(|w| if w { 64 * 64 * 36 } else { 64 * 64 }),
                goal_d2: [0; 2],
            }
        })
        .collect();
    let ev = e.score(&specs, &who, &outcomes);
    assert_eq!(ev.fitness[3], 3.0, "win-win");
    assert!(ev.records[3].iter().all(|g| g.won() && g.distance == 6.0));
    let peer = who.iter().find(|w| w.0 == 3).unwrap().1;
    assert!(ev.records[peer].iter().all(|g| g.lost() && g.distance == 1.0));
    for i in (0..10).filter(|&i| i != 3) {
        assert!(ev.fitness[i] < 0.0, "{i} won nothing and barely moved, yet scored {}", ev.fitness[i]);
    }
}

#[test]
fn the_fittest_half_survives_and_breeds() {
    let be = CpuBackend::new(None).unwrap();
    let mut e = Evolution::new(&small_cfg().validated().unwrap(), world::training_worlds()).unwrap();
    for _ in 0..3 {
        let before = e.population.clone();
        let ev = e.evaluate(&be).unwrap();
        let stats = e.step(&be).unwrap();
        let n = before.len();
        // the survivors are individuals of the old population, fittest first
        let idx: Vec<usize> = e.population[..n / 2]
            .iter()
            .map(|g| before.iter().position(|b| Arc::ptr_eq(b, g)).expect("survivor from the old population"))
            .collect();
        let fs: Vec<f64> = idx.iter().map(|&i| ev.fitness[i]).collect();
        assert!(fs.windows(2).all(|w| w[0] >= w[1]), "survivors in rank order: {fs:?}");
        let cutoff = fs[n / 2 - 1];
        for (i, f) in ev.fitness.iter().enumerate() {
            if !idx.contains(&i) {
                assert!(*f <= cutoff, "individual {i} with fitness {f} was dropped above the cutoff {cutoff}");
            }
        }
        assert_eq!(stats.best, fs[0]);
        // offspring are new genomes (mutants)
        for g in &e.population[n / 2..] {
            assert!(!before.iter().any(|b| Arc::ptr_eq(b, g)));
        }
        assert_eq!(stats.wins + stats.draws, stats.games);
    }
}

#[test]
fn graduation_moves_the_incremental_schedule_only() {
    let be = CpuBackend::new(None).unwrap();
    let mut cfg = small_cfg();
    cfg.evolve.graduation_fraction = 0.0; // every generation graduates
    let mut e = Evolution::new(&cfg.validated().unwrap(), world::training_worlds()).unwrap();
    let worlds: Vec<String> = (0..9).map(|_| e.step(&be).unwrap().world).collect();
    assert_eq!(worlds[..7], ["01-arena", "02-wall", "03-walls", "04-rooms", "05-corridors", "06-halls", "07-maze"]);
    assert_eq!(worlds[7], "01-arena", "cycles back to world 01");
    cfg.evolve.mode = ctf_evo::config::Mode::AllInOne;
    let mut e = Evolution::new(&cfg.validated().unwrap(), world::training_worlds()).unwrap();
    assert!((0..4).all(|_| e.step(&be).unwrap().world == "07-maze"));
    assert_eq!(e.graduations, 0);
    cfg.evolve.mode = ctf_evo::config::Mode::Incremental;
    cfg.evolve.graduation_fraction = 1.0; // only a generation in which every game has a winner graduates
    let mut e = Evolution::new(&cfg.validated().unwrap(), world::training_worlds()).unwrap();
    for _ in 0..3 {
        let s = e.step(&be).unwrap();
        assert_eq!(s.graduated, s.wins == s.games);
    }
}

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
    args.extend(SMALL.iter().map(|s| s.to_string()));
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
    assert_eq!(csv_without_seconds(&a), csv_without_seconds(&b));
    for f in ["checkpoint.json", "best.json", "hall.jsonl", "champion.json", "config.toml", "run.json"] {
        assert_eq!(std::fs::read(a.join(f)).unwrap(), std::fs::read(b.join(f)).unwrap(), "{f} differs");
    }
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
fn bad_evolution_parameters_are_refused_before_any_work() {
    let cases: &[(&[&str], &str)] = &[
        (&["--pop", "7"], "evolve.population = 7 must be even"),
        (&["--pop", "2"], "at least 4"),
        (&["--generations", "0"], "evolve.generations = 0"),
        (&["--mode", "sideways"], "evolve.mode = \"sideways\" is unknown"),
    ];
    for (extra, want) in cases {
        let d = tmp("bad");
        let mut args = vec!["evolve", "--out", d.to_str().unwrap(), "--quiet"];
        args.extend_from_slice(extra);
        let o = ctf(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{extra:?}");
        assert!(err.contains(want), "{extra:?}: {err}");
        assert!(!d.exists(), "{extra:?}: work started (the run directory exists)");
    }
}

#[test]
fn tournament_reports_records_with_intervals_and_plots() {
    let plot = tmp("plot").with_extension("png");
    let o = ctf(&[
        "tournament",
        "--controller",
        "idle",
        "random:4",
        "--games",
        "24",
        "--max-steps",
        "300",
        "--json",
        "--plot",
        plot.to_str().unwrap(),
        "--backend",
        "cpu",
    ]);
    ok(&o);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let recs = v["records"].as_array().unwrap();
    assert_eq!(recs.len(), 2);
    for r in recs {
        let (w, l, d) = (r["wins"].as_u64().unwrap(), r["losses"].as_u64().unwrap(), r["draws"].as_u64().unwrap());
        assert_eq!(w + l + d, 24);
        for (k, ci) in [(w, &r["wins_ci"]), (l, &r["losses_ci"]), (d, &r["draws_ci"])] {
            let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
            let rate = k as f64 / 24.0;
            assert!(lo <= rate && rate <= hi && lo >= 0.0 && hi <= 1.0);
        }
    }
    assert_eq!(recs[0]["wins"], 0, "idle never wins");
    // behaviour, from the same games replayed on the CPU: idle never moves nor captures; kb (its
    // opponent) captures exactly in the games it won
    let (idle, kb) = (&recs[0]["behaviour"], &recs[0]["opponent_behaviour"]);
    assert_eq!(
        (idle["capture_share"].as_f64(), idle["path_length"].as_f64(), idle["straightness"].as_f64()),
        (Some(0.0), Some(0.0), Some(0.0))
    );
    assert_eq!(kb["capture_share"].as_f64().unwrap(), recs[0]["losses"].as_f64().unwrap() / 24.0);
    let steps: Vec<u64> = kb["capture_steps"].as_array().unwrap().iter().map(|x| x.as_u64().unwrap()).collect();
    assert!(steps.len() == 5 && steps.windows(2).all(|w| w[0] <= w[1]) && steps[4] <= 300, "{steps:?}");
    assert!(
        kb["path_length"].as_f64().unwrap() > 1.0
            && kb["straightness"].as_f64().unwrap() > 0.0
            && kb["straightness"].as_f64().unwrap() <= 1.0
    );
    assert!(kb["spread"].as_f64().unwrap() > 0.0 && (0.0..=1.0).contains(&idle["near_own_goal"].as_f64().unwrap()));
    assert_eq!(idle["contact_steps"], kb["contact_steps"], "a contact touches both teams");
    assert!(recs[0]["losses"].as_u64().unwrap() > 0, "kb captures against idle");
    assert_eq!(&std::fs::read(&plot).unwrap()[..4], b"\x89PNG");
    // same starts for every controller: the same controller twice gives the same record
    let o = ctf(&[
        "tournament",
        "--controller",
        "random:4",
        "random:4",
        "--games",
        "24",
        "--max-steps",
        "300",
        "--json",
        "--backend",
        "cpu",
    ]);
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["records"][0]["wins"], v["records"][1]["wins"]);
    assert_eq!(v["records"][0]["wins"], recs[1]["wins"]);
    // bad input
    let o = ctf(&["tournament", "--controller", "/nonexistent/best.json"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("unknown controller"));
    let o = ctf(&["tournament", "--controller", "kb", "--world", "nowhere"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("unknown world"));
    let bad = tmp("bad-genome").with_extension("json");
    std::fs::write(&bad, "{\"format\": \"ctf-evo genome\"").unwrap();
    let o = ctf(&["tournament", "--controller", bad.to_str().unwrap()]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("not a genome file"));
    std::fs::remove_file(bad).ok();
}

#[test]
fn several_pairs_per_generation_and_several_maze_layouts() {
    let mut cfg = small_cfg();
    cfg.evolve.pairs_per_generation = 3;
    cfg.evolve.maze_layouts = 5;
    cfg.evolve.mode = ctf_evo::config::Mode::AllInOne;
    let e = Evolution::new(&cfg.validated().unwrap(), world::training_worlds()).unwrap();
    assert_eq!(e.stage_worlds().len(), 5, "the last stage draws from five layouts");
    let (specs, who) = e.pairing();
    assert_eq!(specs.len(), 10 * 3, "each pair plays three reciprocal pairs");
    let mut layouts = std::collections::HashSet::new();
    for k in 0..specs.len() / 2 {
        let (a, b) = (&specs[2 * k], &specs[2 * k + 1]);
        assert_eq!((a.start_seed, a.world), (b.start_seed, b.world), "a reciprocal pair shares start and layout");
        assert_eq!(who[2 * k], (who[2 * k + 1].1, who[2 * k + 1].0));
        layouts.insert(a.world);
    }
    let seeds: std::collections::HashSet<u64> = specs.iter().map(|s| s.start_seed).collect();
    assert_eq!(seeds.len(), 15, "every reciprocal pair has its own start");
    assert!(layouts.len() > 1);
    let be = CpuBackend::new(None).unwrap();
    let ev = e.evaluate(&be).unwrap();
    assert!(ev.records.iter().all(|r| r.len() == 6));
    assert_eq!(ev.games, 30);
    // in an early stage there is one world, and one layout per game
    let mut cfg = small_cfg();
    cfg.evolve.maze_layouts = 5;
    let e = Evolution::new(&cfg.validated().unwrap(), world::training_worlds()).unwrap();
    assert_eq!(e.stage_worlds().len(), 1);
    assert!(e.pairing().0.iter().all(|s| s.world == 0));
}

#[test]
fn the_champion_is_the_best_validation_record_among_the_final_population_and_best() {
    use ctf_evo::evolve::champion::{pick_champion, CHAMPION_SEED, CHAMPION_WORLD};
    let mut cfg = small_cfg();
    cfg.evolve.champion_games = 10;
    let mut e = Evolution::new(&cfg.validated().unwrap(), world::training_worlds()).unwrap();
    let backend = CpuBackend::new(None).unwrap();
    for _ in 0..3 {
        e.step(&backend).unwrap();
    }
    let (c, g) = pick_champion(&e, &backend).unwrap().expect("a champion");
    // every candidate's record, played independently
    let mut cands: Vec<(String, Controller)> = e
        .population
        .iter()
        .enumerate()
        .map(|(i, g)| (format!("population[{i}]"), Controller::Net(g.clone())))
        .collect();
    cands.push(("best".into(), Controller::Net(e.best.as_ref().unwrap().genome.clone())));
    let recs = ctf_evo::eval::tournament(
        &cfg.validated().unwrap(),
        &e.worlds[CHAMPION_WORLD],
        &cands,
        &Controller::Kb,
        10,
        CHAMPION_SEED,
        &backend,
    )
    .unwrap();
    let score = |r: &ctf_evo::eval::Record| (r.wins as i64 - r.losses as i64, r.wins);
    let top = recs.iter().map(score).max().unwrap();
    let first = recs.iter().position(|r| score(r) == top).unwrap();
    assert_eq!(c.candidate, cands[first].0, "the earliest of the best records");
    assert_eq!((c.wins, c.losses, c.draws, c.games), (recs[first].wins, recs[first].losses, recs[first].draws, 10));
    assert_eq!((c.generation, c.world.as_str(), c.seed), (3, "07-maze", CHAMPION_SEED));
    let Controller::Net(want) = &cands[first].1 else { unreachable!() };
    assert_eq!(&*g, &**want);
    // played in batches of one candidate each: the same pick
    let (c1, g1) = ctf_evo::evolve::champion::pick_champion_batched(&e, &backend, 7).unwrap().expect("a champion");
    assert_eq!((c1, &*g1), (c.clone(), &*g));
    // none when switched off
    cfg.evolve.champion_games = 0;
    e.cfg = cfg.validated().unwrap();
    assert!(pick_champion(&e, &backend).unwrap().is_none());
}

#[test]
fn evolve_writes_the_champion_and_a_continued_run_picks_it_again() {
    let d = tmp("champion");
    let evolve = |d: &Path, extra: &[&str]| evolve(d, &[&["--method", "paper"], extra].concat());
    ok(&evolve(&d, &["--generations", "2", "--champion-games", "6"]));
    let run =
        |d: &Path| -> Value { serde_json::from_str(&std::fs::read_to_string(d.join("run.json")).unwrap()).unwrap() };
    let c = run(&d)["champion"].clone();
    assert_eq!(c["generation"], 2);
    assert_eq!(c["games"], 6);
    let champion = std::fs::read(d.join("champion.json")).unwrap();
    // it is a genome file that tournament plays
    ok(&ctf(&[
        "tournament",
        "--controller",
        d.join("champion.json").to_str().unwrap(),
        "--games",
        "2",
        "--max-steps",
        "50",
        "--backend",
        "cpu",
    ]));
    // resuming the finished run plays nothing and keeps the champion
    ok(&evolve(&d, &["--generations", "2", "--champion-games", "6", "--resume"]));
    assert_eq!(std::fs::read(d.join("champion.json")).unwrap(), champion);
    assert_eq!(run(&d)["champion"], c);
    // continuing to more generations picks the champion of the new last generation
    ok(&evolve(&d, &["--generations", "4", "--champion-games", "6", "--resume"]));
    assert_eq!(run(&d)["champion"]["generation"], 4);
    // the same as a run that went to 4 at once
    let e = tmp("champion-straight");
    ok(&evolve(&e, &["--generations", "4", "--champion-games", "6"]));
    assert_eq!(std::fs::read(d.join("champion.json")).unwrap(), std::fs::read(e.join("champion.json")).unwrap());
    assert_eq!(run(&d)["champion"], run(&e)["champion"]);
    // with --champion-games 0 there is none
    let f = tmp("no-champion");
    ok(&evolve(&f, &["--generations", "1", "--champion-games", "0"]));
    assert!(!f.join("champion.json").exists() && run(&f)["champion"].is_null());
    for x in [d, e, f] {
        std::fs::remove_dir_all(x).ok();
    }
}

#[test]
fn initial_wiring_connects_every_sector_of_the_classes_named_to_both_motors() {
    use ctf_evo::config::SensorClass;
    use ctf_evo::net::N_INPUTS;
    let plain = Evolution::new(&small_cfg().validated().unwrap(), world::training_worlds()).unwrap();
    let mut cfg = small_cfg();
    cfg.evolve.initial_wiring = vec![SensorClass::OpponentGoal, SensorClass::Wall];
    let wired = Evolution::new(&cfg.validated().unwrap(), world::training_worlds()).unwrap();
    for (p, w) in plain.population.iter().zip(&wired.population) {
        let outputs = [(N_INPUTS + w.hidden) as u32, (N_INPUTS + w.hidden + 1) as u32];
        for from in (0..30).chain(120..150) {
            for to in outputs {
                assert_eq!(w.connections.iter().filter(|c| c.from == from && c.to == to).count(), 1, "{from} -> {to}");
            }
        }
        // the random part is the plain population's, the wiring added after it
        assert_eq!(w.hidden, p.hidden);
        assert_eq!(&w.connections[..p.connections.len()], &p.connections[..]);
        assert!(w.connections.len() > p.connections.len() + 100);
        w.validate(&cfg.net).unwrap();
    }
    // a class named twice, or more connections than the cap, is refused
    cfg.evolve.initial_wiring = vec![SensorClass::Wall, SensorClass::Wall];
    assert!(format!("{:#}", cfg.validated().unwrap_err()).contains("names \"wall\" twice"));
    cfg.evolve.initial_wiring = vec![SensorClass::Wall, SensorClass::OpponentGoal];
    cfg.net.max_connections = 100;
    assert!(format!("{:#}", cfg.validated().unwrap_err()).contains("above net.max_connections = 100"));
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
