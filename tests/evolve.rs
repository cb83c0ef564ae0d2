//! Evolution's mechanics: pairing into reciprocal pairs, each individual scored from its own team,
//! selection, graduation, several pairs and maze layouts a generation, the initial wiring, and bad
//! parameters refused before any work.

mod common;

use common::{ctf, paper_config as small_cfg, tmp_dir as tmp};
use ctf_evo::backend::cpu::CpuBackend;
use ctf_evo::evolve::Evolution;
use ctf_evo::game::Controller;
use ctf_evo::world;
use std::sync::Arc;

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
