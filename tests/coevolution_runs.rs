//! Coevolution's run directory: the hall of fame, progress and diversity columns, the CIAO matrix and
//! master tournament read from it, generated mazes resumed exactly, and older run directories resumed
//! only as what they were.

mod common;

use common::{coevolution_config as small, ctf, evolve_small as evolve, ok, tmp_dir as tmp};
use ctf_evo::backend::cpu::CpuBackend;
use ctf_evo::config::{Config, Method};
use ctf_evo::evolve::Evolution;
use ctf_evo::game::Controller;
use ctf_evo::world;
use serde_json::Value;
use std::collections::HashSet;
use std::path::Path;

#[test]
fn the_hall_of_fame_progress_and_diversity_are_in_the_run_directory() {
    let d = tmp("hall");
    let cfgfile = d.with_extension("toml");
    std::fs::write(&cfgfile, "[coevolution]\nprogress_every = 2\nprogress_games = 6\n").unwrap();
    ok(&evolve(&d, &["--generations", "5", "--config", cfgfile.to_str().unwrap()]));
    let hall = std::fs::read_to_string(d.join("hall.jsonl")).unwrap();
    assert_eq!(hall.lines().count(), 5);
    let ck: Value = serde_json::from_str(&std::fs::read_to_string(d.join("checkpoint.json")).unwrap()).unwrap();
    let csv = std::fs::read_to_string(d.join("generations.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv.lines().skip(1).map(|l| l.split(',').collect()).collect();
    assert_eq!(csv.lines().next().unwrap(), ctf_evo::rundir::CSV_HEADER_COEVOLUTION);
    for (i, (line, row)) in hall.lines().zip(&rows).enumerate() {
        let h: Value = serde_json::from_str(line).unwrap();
        assert_eq!(h["generation"], i + 1);
        // the hall entry is the generation's fittest individual
        assert_eq!(h["fitness"].as_f64().unwrap(), row[2].parse::<f64>().unwrap());
        // progress every second generation: 6 games against kb and 6 against earlier champions
        let measured: Vec<u32> = row[8..14].iter().filter(|x| !x.is_empty()).map(|x| x.parse().unwrap()).collect();
        if (i + 1) % 2 == 0 {
            assert_eq!(measured.len(), 6);
            assert_eq!(measured[..3].iter().sum::<u32>(), 6);
            assert_eq!(measured[3..].iter().sum::<u32>(), 6);
        } else {
            assert!(measured.is_empty(), "{row:?}");
        }
        let distinct: f64 = row[14].parse().unwrap();
        assert!(distinct > 0.0 && distinct <= 1.0);
        assert!(row[15].parse::<f64>().unwrap() >= 0.0 && row[16].parse::<f64>().unwrap() >= 0.0);
    }
    assert_eq!(ck["hall"].as_array().unwrap().len(), 5);
    // a hall entry is a controller
    let spec = format!("{}@3", d.join("hall.jsonl").display());
    ok(&ctf(&["play", "--red", &spec, "--games", "2", "--max-steps", "50", "--backend", "cpu"]));
    let o =
        ctf(&["play", "--red", &format!("{}@9", d.join("hall.jsonl").display()), "--games", "2", "--backend", "cpu"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("generations 1 to 5"));
    // different options, different runs: sharing off changes the trajectory
    let e = tmp("no-sharing");
    std::fs::write(&cfgfile, "[coevolution]\nprogress_every = 2\nprogress_games = 6\nsharing = false\n").unwrap();
    ok(&evolve(&e, &["--generations", "5", "--config", cfgfile.to_str().unwrap()]));
    assert_ne!(std::fs::read(d.join("hall.jsonl")).unwrap(), std::fs::read(e.join("hall.jsonl")).unwrap());
    std::fs::remove_file(cfgfile).ok();
    std::fs::remove_dir_all(d).ok();
    std::fs::remove_dir_all(e).ok();
}

/// `ctf evolve` with `args` in run directory `d` is refused, saying each of `needles`, and its checkpoint
/// is unchanged.
/// Rewrite a run's config.toml as `edit` says (an older version's run directory had fewer keys).
fn edit_config(d: &Path, edit: impl FnOnce(&mut toml::Value)) {
    let p = d.join("config.toml");
    let mut c: toml::Value = toml::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    edit(&mut c);
    std::fs::write(&p, toml::to_string(&c).unwrap()).unwrap();
}

fn refused_resume(d: &Path, args: &[&str], needles: &[&str]) {
    let path = d.join("checkpoint.json");
    let before = std::fs::read(&path).unwrap();
    let o = evolve(d, args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && needles.iter().all(|n| err.contains(n)), "{err}");
    assert_eq!(std::fs::read(&path).unwrap(), before, "a refused resume changes nothing");
}

#[test]
fn an_older_run_directory_resumes_as_the_paper_method_only() {
    let d = tmp("old");
    ok(&evolve(&d, &["--generations", "2", "--method", "paper", "--champion-games", "4"]));
    // make it a checkpoint of the first version: no hall, no method key, no coevolution section
    let path = d.join("checkpoint.json");
    let mut ck: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    ck["version"] = 1.into();
    ck.as_object_mut().unwrap().remove("hall");
    ck["config"].as_object_mut().unwrap().remove("coevolution");
    ck["config"]["evolve"].as_object_mut().unwrap().remove("method");
    std::fs::write(&path, serde_json::to_string(&ck).unwrap()).unwrap();
    // and its config.toml, which had neither (a resume reads it)
    edit_config(&d, |c| {
        c.as_table_mut().unwrap().remove("coevolution");
        c["evolve"].as_table_mut().unwrap().remove("method");
    });
    refused_resume(
        &d,
        &["--generations", "4", "--resume", "--champion-games", "4"],
        &["evolve.method = \"paper\" in the checkpoint", "--method paper"],
    );
    ok(&evolve(&d, &["--generations", "4", "--resume", "--method", "paper", "--champion-games", "4"]));
    let hall = std::fs::read_to_string(d.join("hall.jsonl")).unwrap();
    assert_eq!(
        hall.lines()
            .map(|l| serde_json::from_str::<Value>(l).unwrap()["generation"].as_u64().unwrap())
            .collect::<Vec<_>>(),
        vec![3, 4]
    );
    let ck: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(ck["version"], 4);
    // and it resumes once more from its own checkpoint
    ok(&evolve(&d, &["--generations", "5", "--resume", "--method", "paper", "--champion-games", "4"]));
    assert_eq!(std::fs::read_to_string(d.join("hall.jsonl")).unwrap().lines().count(), 3);
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn a_version_2_coevolution_run_resumes_with_the_mutation_variation_only() {
    let d = tmp("v2");
    ok(&evolve(&d, &["--generations", "2"]));
    // a checkpoint of version 2: its config has no variation keys
    let path = d.join("checkpoint.json");
    let mut ck: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    ck["version"] = 2.into();
    for k in ["variation", "initial_sector_mutations"] {
        ck["config"]["coevolution"].as_object_mut().unwrap().remove(k);
    }
    std::fs::write(&path, serde_json::to_string(&ck).unwrap()).unwrap();
    edit_config(&d, |c| {
        for k in ["variation", "initial_sector_mutations"] {
            c["coevolution"].as_table_mut().unwrap().remove(k);
        }
    });
    refused_resume(
        &d,
        &["--generations", "3", "--resume"],
        &[
            "coevolution.variation = \"mutation\" in the checkpoint",
            "older version resumes only with coevolution.variation",
        ],
    );
    let cfgfile = d.with_extension("toml");
    std::fs::write(&cfgfile, "[coevolution]\nvariation = \"mutation\"\n").unwrap();
    ok(&evolve(&d, &["--generations", "3", "--resume", "--config", cfgfile.to_str().unwrap()]));
    let ck: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    assert_eq!(
        (ck["version"].as_u64(), ck["config"]["coevolution"]["variation"].as_str()),
        (Some(4), Some("mutation"))
    );
    std::fs::remove_file(cfgfile).ok();
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn a_version_3_run_without_generated_mazes_resumes_as_it_was_made() {
    // version 3 had no coevolution.maze_shapes, and no generated mazes by default: a run of it, its
    // config.toml and checkpoint without the keys, resumes with none (the defaults now have eight)
    let d = tmp("v3");
    let cfgfile = d.with_extension("toml");
    std::fs::write(&cfgfile, "[coevolution]\ngenerated_mazes = 0\n").unwrap();
    ok(&evolve(&d, &["--generations", "2", "--config", cfgfile.to_str().unwrap()]));
    let path = d.join("checkpoint.json");
    let mut ck: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    ck["version"] = 3.into();
    for k in ["generated_mazes", "maze_shapes"] {
        ck["config"]["coevolution"].as_object_mut().unwrap().remove(k);
    }
    std::fs::write(&path, serde_json::to_string(&ck).unwrap()).unwrap();
    edit_config(&d, |c| {
        for k in ["generated_mazes", "maze_shapes"] {
            c["coevolution"].as_table_mut().unwrap().remove(k);
        }
    });
    ok(&evolve(&d, &["--generations", "3", "--resume"]));
    let ck: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let c = &ck["config"]["coevolution"];
    assert_eq!(
        (ck["version"].as_u64(), c["generated_mazes"].as_u64(), c["maze_shapes"].as_str()),
        (Some(4), Some(0), Some("world-7"))
    );
    std::fs::remove_file(cfgfile).ok();
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn ciao_and_master_tournament_from_a_runs_hall_of_fame() {
    let d = tmp("ciao");
    ok(&evolve(&d, &["--generations", "9"]));
    ok(&ctf(&["ciao", d.to_str().unwrap(), "--every", "3", "--pairs", "2", "--quiet", "--backend", "cpu"]));
    let csv = std::fs::read_to_string(d.join("ciao.csv")).unwrap();
    let cells: Vec<Vec<i64>> =
        csv.lines().skip(1).map(|l| l.split(',').take(5).map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(cells.len(), 9, "generations 3, 6, 9 against each other");
    for c in &cells {
        assert_eq!(c[2] + c[3] + c[4], 4, "two reciprocal pairs a cell");
        // a reciprocal pair of i against j is the same two games as j against i: the matrix is antisymmetric
        let mirror = cells.iter().find(|m| m[0] == c[1] && m[1] == c[0]).unwrap();
        assert_eq!((c[2], c[3], c[4]), (mirror[3], mirror[2], mirror[4]), "{c:?} {mirror:?}");
    }
    // cell (9, 3) is what `play` gives on the cell's starts
    let hall = d.join("hall.jsonl");
    let cfg = Config::load(&d.join("config.toml")).unwrap();
    let h = ctf_evo::rundir::load_hall(&hall, &cfg.net).unwrap();
    let w = world::training_worlds().swap_remove(6);
    let ms: Vec<_> = (0..2)
        .map(|p| ctf_evo::evolve::matches::Match {
            a: Controller::Net(h[8].genome.clone()),
            b: Controller::Net(h[2].genome.clone()),
            world: 0,
            start_seed: ctf_evo::evolve::ancestry::start_seed(ctf_evo::evolve::ancestry::CIAO_SEED, 9, 3, p),
        })
        .collect();
    let want = ctf_evo::evolve::matches::total(
        &ctf_evo::evolve::matches::play(&cfg, &[w], &ms, &CpuBackend::new(None).unwrap()).unwrap(),
    );
    let cell = cells.iter().find(|c| c[0] == 9 && c[1] == 3).unwrap();
    assert_eq!([cell[2] as u32, cell[3] as u32, cell[4] as u32], want);
    // every cell has starts of its own
    assert_ne!(ctf_evo::evolve::ancestry::start_seed(1, 3, 9, 0), ctf_evo::evolve::ancestry::start_seed(1, 3, 6, 0));
    assert_eq!(ctf_evo::evolve::ancestry::start_seed(1, 3, 9, 1), ctf_evo::evolve::ancestry::start_seed(1, 9, 3, 1));
    assert_eq!(&std::fs::read(d.join("ciao.png")).unwrap()[..4], b"\x89PNG");
    let svg = d.join("c.svg");
    ok(&ctf(&[
        "ciao",
        d.to_str().unwrap(),
        "--every",
        "4",
        "-o",
        svg.to_str().unwrap(),
        "--quiet",
        "--backend",
        "cpu",
    ]));
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg") && d.join("c.csv").exists());
    ok(&ctf(&["master", d.to_str().unwrap(), "--opponents-every", "3", "--pairs", "2", "--quiet", "--backend", "cpu"]));
    let csv = std::fs::read_to_string(d.join("master.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv.lines().skip(1).map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.iter().map(|r| r[0] as u32).collect::<Vec<_>>(), (1..=9).collect::<Vec<_>>());
    for r in &rows {
        assert_eq!((r[1], r[2] + r[3] + r[4]), (12.0, 12.0), "three opponents, two pairs each");
        assert!((r[5] - (r[2] - r[3]) / 12.0).abs() < 1e-4);
    }
    assert_eq!(&std::fs::read(d.join("master.png")).unwrap()[..4], b"\x89PNG");
    // no hall of fame: a clear error
    let o = ctf(&["ciao", "/nonexistent-run", "--backend", "cpu"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("config.toml"));
    std::fs::write(d.join("hall.jsonl"), "{\"generation\": 1}\n").unwrap();
    let o = ctf(&["master", d.to_str().unwrap(), "--backend", "cpu"]);
    assert!(
        !o.status.success() && String::from_utf8_lossy(&o.stderr).contains("hall.jsonl:1: not a hall-of-fame entry"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    std::fs::remove_dir_all(d).ok();
}

#[test]
fn generated_mazes_give_each_generation_mazes_of_its_own_and_resume_exactly() {
    let be = CpuBackend::new(None).unwrap();
    let mut cfg = small();
    cfg.evolve.mode = ctf_evo::config::Mode::AllInOne;
    cfg.coevolution.generated_mazes = 3;
    cfg.coevolution.maze_shapes = ctf_evo::config::MazeShapes::World7;
    let names = |e: &Evolution| e.stage_worlds().iter().map(|w| w.name.clone()).collect::<Vec<_>>();
    let mut e = Evolution::new(&cfg.validated().unwrap(), world::training_worlds()).unwrap();
    let first = names(&e);
    assert_eq!(first.len(), 3);
    assert!(first.iter().all(|n| n.starts_with("gen-")), "{first:?}");
    let eval = world::evaluation_world();
    assert!(e.stage_worlds().iter().all(|w| w.cells != eval.cells && (w.width, w.height) == (24, 18)));
    // every pair draws one of the generation's mazes; with 15 pairs, more than one is used
    let (specs, _) = e.pairing();
    let used: HashSet<usize> = specs.iter().map(|s| s.world).collect();
    assert!(used.len() > 1 && used.iter().all(|&w| w < 3), "{used:?}");
    assert_eq!(
        names(&Evolution::new(&cfg.validated().unwrap(), world::training_worlds()).unwrap()),
        first,
        "a function of the seed"
    );
    e.step(&be).unwrap();
    let second = names(&e);
    assert!(second.iter().all(|n| !first.contains(n)), "new mazes each generation: {first:?} {second:?}");
    // the panel plays in eight mazes of its own, fixed over the run
    let panel: Vec<String> = e.panel_worlds().iter().map(|w| w.name.clone()).collect();
    assert_eq!(panel.len(), 8);
    assert!(panel.iter().all(|n| !first.contains(n) && !second.contains(n)));
    e.step(&be).unwrap();
    assert_eq!(e.panel_worlds().iter().map(|w| w.name.clone()).collect::<Vec<_>>(), panel);
    // resumed from a checkpoint, a run goes on in the same mazes as one never stopped
    let text = ctf_evo::evolve::checkpoint::to_json(&e).unwrap();
    let mut r =
        ctf_evo::evolve::checkpoint::from_json(&text, &cfg.validated().unwrap(), world::training_worlds()).unwrap();
    assert_eq!(names(&r), names(&e));
    e.step(&be).unwrap();
    r.step(&be).unwrap();
    assert_eq!(e.population, r.population);
    assert_eq!(e.hall.last().map(|h| h.fitness), r.hall.last().map(|h| h.fitness));
    // of varied shape: other sizes, other names, a function of the seed too, resumed alike
    let mut varied = cfg.clone();
    varied.coevolution.maze_shapes = ctf_evo::config::MazeShapes::Varied;
    varied.coevolution.generated_mazes = 8;
    let mut v = Evolution::new(&varied.validated().unwrap(), world::training_worlds()).unwrap();
    let shapes: HashSet<(usize, usize)> = v.stage_worlds().iter().map(|w| (w.width, w.height)).collect();
    assert!(shapes.len() > 2 && names(&v).iter().all(|n| n.starts_with("genv-")), "{shapes:?}");
    assert!(v.panel_worlds().iter().all(|w| w.name.starts_with("genv-")));
    v.step(&be).unwrap();
    let text = ctf_evo::evolve::checkpoint::to_json(&v).unwrap();
    let mut rv =
        ctf_evo::evolve::checkpoint::from_json(&text, &varied.validated().unwrap(), world::training_worlds()).unwrap();
    assert_eq!(names(&rv), names(&v));
    v.step(&be).unwrap();
    rv.step(&be).unwrap();
    assert_eq!(v.population, rv.population);
    // mixed: every other maze of each set varied
    varied.coevolution.maze_shapes = ctf_evo::config::MazeShapes::Mixed;
    let m = Evolution::new(&varied.validated().unwrap(), world::training_worlds()).unwrap();
    for (k, n) in names(&m).iter().chain(m.panel_worlds().iter().map(|w| &w.name)).enumerate() {
        assert_eq!(n.starts_with("genv-"), k % 2 == 1, "{k}: {n}");
    }
    // the option is the last stage's: an incremental run starts in 01-arena; the paper method ignores it
    cfg.evolve.mode = ctf_evo::config::Mode::Incremental;
    assert_eq!(names(&Evolution::new(&cfg.validated().unwrap(), world::training_worlds()).unwrap()), ["01-arena"]);
    cfg.evolve.mode = ctf_evo::config::Mode::AllInOne;
    cfg.evolve.method = Method::Paper;
    assert_eq!(names(&Evolution::new(&cfg.validated().unwrap(), world::training_worlds()).unwrap()), ["07-maze"]);
    // and generated mazes change a run: a different hall than the hand-drawn 07-maze gives
    cfg.evolve.method = Method::Coevolution;
    let mut hand = small();
    hand.evolve.mode = ctf_evo::config::Mode::AllInOne;
    let mut h = Evolution::new(&hand.validated().unwrap(), world::training_worlds()).unwrap();
    let mut g = Evolution::new(&cfg.validated().unwrap(), world::training_worlds()).unwrap();
    for _ in 0..2 {
        h.step(&be).unwrap();
        g.step(&be).unwrap();
    }
    assert_ne!(h.population, g.population);
}
