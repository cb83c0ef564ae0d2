//! Judging controllers: the tournament's records with intervals and its chart, and the paper method's
//! champion, the best validation record among the final population and the fittest so far, written
//! at the end of a run and picked again when a finished run is continued.

mod common;

use common::{ctf, evolve_quick as evolve, ok, paper_config as small_cfg, tmp_dir as tmp};
use ctf_evo::backend::cpu::CpuBackend;
use ctf_evo::evolve::Evolution;
use ctf_evo::game::Controller;
use ctf_evo::world;
use serde_json::Value;
use std::path::Path;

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
    // per robot, by rank: three ranks a team; rank 0 the most time near its own goal; the ranks' paths
    // average to the team's; idle robots never move (stuck in every whole window) and never see
    let ranks = |b: &Value| b["robots"].as_array().unwrap().clone();
    let f = |r: &Value, k: &str| r[k].as_f64().unwrap();
    for b in [idle, kb] {
        let rs = ranks(b);
        assert_eq!(rs.len(), 3);
        assert!(rs.windows(2).all(|w| f(&w[0], "near_own_goal") >= f(&w[1], "near_own_goal")), "{rs:?}");
        let mean_path = rs.iter().map(|r| f(r, "path_length")).sum::<f64>() / 3.0;
        assert!((mean_path - f(b, "path_length")).abs() < 1e-9, "{mean_path} {}", b["path_length"]);
        for r in &rs {
            for k in ["near_own_goal", "opponent_half", "stuck", "sighted_goal"] {
                assert!((0.0..=1.0).contains(&f(r, k)), "{k} {r}");
            }
        }
    }
    for r in ranks(idle) {
        assert_eq!((f(&r, "path_length"), f(&r, "sighted_goal"), f(&r, "first_sight")), (0.0, 0.0, 0.0));
        assert!(f(&r, "stuck") > 0.5, "idle robots are stuck in every whole window: {r}");
    }
    for r in ranks(kb) {
        assert!(f(&r, "stuck") < f(&ranks(idle)[0], "stuck"), "kb moves: {r}");
    }
    let sighted = ranks(kb).iter().map(|r| f(r, "sighted_goal")).fold(0.0, f64::max);
    assert!(sighted > 0.0 && f(&ranks(kb)[0], "first_sight") >= 0.0, "kb captured, so it saw the goal");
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
