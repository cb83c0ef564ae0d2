//! The coevolution method: distinct peers, hall-of-fame opponents, each individual scored from its own
//! games, the approach bonus, the kb-free champion panel (kb never plays in training or selection),
//! the sector variation's networks (linear, and with mirrored hidden pairs), and its configs checked.

mod common;

use common::{coevolution_config as small, evolve_small as evolve, ok, tmp_dir as tmp};
use ctf_evo::backend::cpu::CpuBackend;
use ctf_evo::backend::Backend;
use ctf_evo::config::{ChampionRule, Config, Method};
use ctf_evo::evolve::Evolution;
use ctf_evo::game::{Batch, Controller, Outcome, CTRL_KB, DRAW, GREEN_WINS, RED_WINS};
use ctf_evo::world;
use serde_json::Value;
use std::collections::HashSet;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

/// The CPU backend, counting the games that a kb team played.
struct Spy {
    cpu: CpuBackend,
    kb_games: AtomicUsize,
    games: AtomicUsize,
}

impl Backend for Spy {
    fn name(&self) -> String {
        "spy".into()
    }
    fn play_steps(&self, batch: &mut Batch, steps: u32) -> anyhow::Result<()> {
        self.kb_games
            .fetch_add(batch.games.iter().filter(|g| g.controller.contains(&CTRL_KB)).count(), Ordering::SeqCst);
        self.games.fetch_add(batch.games.len(), Ordering::SeqCst);
        self.cpu.play_steps(batch, steps)
    }
}

fn net(c: &Controller) -> &Arc<ctf_evo::net::Genome> {
    match c {
        Controller::Net(g) => g,
        _ => panic!("a network"),
    }
}

#[test]
fn every_individual_meets_distinct_peers_and_the_same_hall_opponents() {
    let be = CpuBackend::new(None).unwrap();
    let mut e = Evolution::new(&small().validated().unwrap(), world::training_worlds()).unwrap();
    // generation 1: no hall yet, three rounds of peers
    let (specs, who) = e.pairing();
    assert_eq!(specs.len(), 10 * 3);
    let mut peers = vec![HashSet::new(); 10];
    for k in 0..specs.len() / 2 {
        let (a, b) = who[2 * k];
        assert_eq!(who[2 * k + 1], (b, a), "colours swapped");
        assert_eq!(specs[2 * k].start_seed, specs[2 * k + 1].start_seed);
        assert!(
            Arc::ptr_eq(net(&specs[2 * k].red), &e.population[a])
                && Arc::ptr_eq(net(&specs[2 * k + 1].red), &e.population[b])
        );
        assert!(a != b && a < 10 && b < 10);
        assert!(peers[a].insert(b) && peers[b].insert(a), "peer {a}-{b} met twice");
    }
    assert!(peers.iter().all(|p| p.len() == 3), "{peers:?}");
    for _ in 0..3 {
        e.step(&be).unwrap();
    }
    assert_eq!(e.hall.len(), 3);
    let (specs, who) = e.pairing();
    assert_eq!(specs.len(), 10 * 3 + 10 * 2 * 2, "peers, then a reciprocal pair per individual per hall opponent");
    let drawn = e.hall_draw();
    assert_eq!(drawn.len(), 2);
    assert_ne!(drawn[0], drawn[1]);
    let hall_games: Vec<usize> = (0..who.len()).step_by(2).filter(|&g| who[g].1 >= 10).collect();
    assert_eq!(hall_games.len(), 20);
    for &g in &hall_games {
        let (i, h) = who[g];
        assert!(Arc::ptr_eq(net(&specs[g].green), &e.hall[drawn[h - 10]].genome));
        assert!(Arc::ptr_eq(net(&specs[g].red), &e.population[i]));
        // every individual plays hall opponent j on the same start
        assert_eq!(specs[g].start_seed, specs[hall_games[(h - 10) * 10]].start_seed);
    }
    // a peer count the population cannot give is refused
    let mut cfg = small();
    cfg.coevolution.peers = 10;
    assert!(format!("{:#}", cfg.validated().unwrap_err()).contains("coevolution.peers = 10"));
}

/// An outcome where `winner` (0 red, 1 green, None: a draw) wins at step 100.
fn outcome(winner: Option<usize>) -> Outcome {
    let (o, step) = match winner {
        Some(0) => (RED_WINS, 100),
        Some(_) => (GREEN_WINS, 100),
        None => (DRAW, 150),
    };
    Outcome {
        outcome: o,
        step,
        capture_step: if winner.is_some() { 100 } else { 0 },
        flags: 0,
        best_d2: [64 * 64 * 4, 64 * 64 * 4],
        goal_d2: [0; 2],
    }
}

#[test]
fn each_individual_is_scored_from_its_own_games() {
    for sharing in [false, true] {
        let mut cfg = small();
        cfg.coevolution.sharing = sharing;
        let be = CpuBackend::new(None).unwrap();
        let mut e = Evolution::new(&cfg.validated().unwrap(), world::training_worlds()).unwrap();
        e.step(&be).unwrap();
        let (specs, who) = e.pairing();
        // individual 3 wins every game it plays, as red or green; every other game is a draw
        let outcomes: Vec<Outcome> = who
            .iter()
            .map(|&(red, green)| {
                outcome(if red == 3 {
                    Some(0)
                } else if green == 3 {
                    Some(1)
                } else {
                    None
                })
            })
            .collect();
        let ev = e.score(&specs, &who, &outcomes);
        assert!(ev.fitness[3] > 0.0, "the winner scores mode 2");
        assert_eq!(ev.records[3].len(), 2 * 4, "three peers and one hall opponent (the hall has one entry)");
        assert!(ev.records[3].iter().all(|g| g.won()));
        for i in (0..10).filter(|&i| i != 3) {
            assert!(ev.fitness[i] <= 0.0, "{i} won nothing yet scored {}", ev.fitness[i]);
            assert!(ev.records[i].iter().all(|g| !g.won()));
        }
        // its peers lost to it: they are the only individuals with losses
        let losers: HashSet<usize> = (0..10).filter(|&i| ev.records[i].iter().any(|g| g.lost())).collect();
        let peers: HashSet<usize> = who.iter().filter(|w| w.0 == 3 && w.1 < 10).map(|w| w.1).collect();
        assert_eq!(losers, peers);
        assert_eq!(ev.wins, outcomes.iter().filter(|o| o.outcome != DRAW).count() as u32);
    }
}

#[test]
fn the_approach_bonus_credits_each_individual_for_its_own_teams_approach() {
    for bonus in [0.0, 1.0] {
        let mut cfg = small();
        cfg.coevolution.approach_bonus = bonus;
        let be = CpuBackend::new(None).unwrap();
        let mut e = Evolution::new(&cfg.validated().unwrap(), world::training_worlds()).unwrap();
        e.step(&be).unwrap();
        let (specs, who) = e.pairing();
        // every game a draw; individual 5's team came within 1 unit of the opponent goal, every other
        // team (its opponents' included) within 10
        let (near, far) = (64 * 64, 64 * 64 * 100);
        let outcomes: Vec<Outcome> = who
            .iter()
            .map(|&(red, green)| Outcome {
                goal_d2: [if red == 5 { near } else { far }, if green == 5 { near } else { far }],
                ..outcome(None)
            })
            .collect();
        let fit = e.score(&specs, &who, &outcomes).fitness;
        let others: Vec<f64> = (0..10).filter(|&i| i != 5).map(|i| fit[i]).collect();
        if bonus == 0.0 {
            assert!(others.iter().all(|&f| f == fit[5]), "no bonus: all equal, {fit:?}");
        } else {
            assert!(others.iter().all(|&f| f < fit[5]), "5 came nearest: {fit:?}");
            assert!(others.windows(2).all(|w| w[0] == w[1]), "the rest came equally near: {fit:?}");
        }
    }
}

#[test]
fn kb_never_plays_in_training_or_selection_and_the_champion_is_the_panels_pick() {
    let mut cfg = small();
    cfg.evolve.generations = 5;
    cfg.coevolution.progress_every = 0;
    cfg.coevolution.panel_size = 3;
    cfg.coevolution.finalists = 4;
    let spy = Spy { cpu: CpuBackend::new(None).unwrap(), kb_games: AtomicUsize::new(0), games: AtomicUsize::new(0) };
    let d = tmp("no-kb");
    let interrupt: &'static std::sync::atomic::AtomicBool =
        Box::leak(Box::new(std::sync::atomic::AtomicBool::new(false)));
    let opts = ctf_evo::evolve::run::RunOptions { out: d.clone(), resume: false, progress: false, interrupt };
    let s = ctf_evo::evolve::run::run(&cfg.validated().unwrap(), &opts, &spy).unwrap();
    assert!(spy.games.load(Ordering::SeqCst) > 0);
    assert_eq!(spy.kb_games.load(Ordering::SeqCst), 0, "kb played in training or selection");
    let (c, g) = s.champion.expect("a champion");
    assert!(c.against.starts_with("panel of 3 champions"), "{}", c.against);
    // the panel's pick, replayed by hand: every candidate's first-round record against the panel
    let text = std::fs::read_to_string(d.join("checkpoint.json")).unwrap();
    let e = ctf_evo::evolve::checkpoint::from_json(&text, &cfg.validated().unwrap(), world::training_worlds()).unwrap();
    assert_eq!(ctf_evo::evolve::panel::pick_champion(&e, &spy.cpu).unwrap().unwrap(), (c.clone(), g.clone()));
    let panel = ctf_evo::evolve::panel::panel(&e);
    assert_eq!(panel, vec![1, 3, 4]);
    let run: Value = serde_json::from_str(&std::fs::read_to_string(d.join("run.json")).unwrap()).unwrap();
    assert_eq!((run["method"].as_str(), run["champion_rule"].as_str()), (Some("coevolution"), Some("panel")));
    assert_eq!(c.games, (3 * 2 * 2) * 5, "two pairs per panel member, then eight more");
    // with the champion rule "kb" (reported apart), kb does play, only in the pick
    cfg.coevolution.champion = ChampionRule::Kb;
    cfg.evolve.champion_games = 6;
    let spy2 = Spy { cpu: CpuBackend::new(None).unwrap(), kb_games: AtomicUsize::new(0), games: AtomicUsize::new(0) };
    let d2 = tmp("kb-rule");
    let s2 = ctf_evo::evolve::run::run(
        &cfg.validated().unwrap(),
        &ctf_evo::evolve::run::RunOptions { out: d2.clone(), ..opts },
        &spy2,
    )
    .unwrap();
    assert_eq!(spy2.kb_games.load(Ordering::SeqCst), 6 * 11, "the final population and best, 6 games each");
    assert_eq!(s2.champion.unwrap().0.against, "kb");
    std::fs::remove_dir_all(d).ok();
    std::fs::remove_dir_all(d2).ok();
}

/// The hall of fame of a short run with the given extra flags, as genomes.
fn hall_genomes(name: &str, extra: &[&str]) -> Vec<ctf_evo::net::Genome> {
    let d = tmp(name);
    let mut args = vec!["--generations", "4"];
    args.extend_from_slice(extra);
    ok(&evolve(&d, &args));
    let caps = ctf_evo::net::NetConfig::default();
    let hall = std::fs::read_to_string(d.join("hall.jsonl")).unwrap();
    let g = hall
        .lines()
        .map(|l| ctf_evo::net::Genome::from_value(serde_json::from_str::<Value>(l).unwrap()["genome"].clone(), &caps))
        .collect::<Result<Vec<_>, _>>()
        .unwrap();
    std::fs::remove_dir_all(d).ok();
    g
}

#[test]
fn the_sector_variation_evolves_mirror_symmetric_networks_that_read_the_whole_field_of_view() {
    let reads = |g: &ctf_evo::net::Genome| g.connections.iter().map(|c| c.from).collect::<HashSet<u32>>().len();
    for g in hall_genomes("sector", &[]) {
        assert_eq!(g.hidden, 0);
        assert!(reads(&g) >= 30, "a sector network reads {} inputs", reads(&g));
        // sector s of a class into the left motor weighs what sector 29 - s does into the right one
        let w: std::collections::HashMap<(u32, u32), i32> =
            g.connections.iter().map(|c| ((c.from, c.to), c.weight)).collect();
        let mirror = |f: u32| if f == 150 { f } else { f - f % 30 + 29 - f % 30 };
        for c in &g.connections {
            let other = if c.to == 151 { 152 } else { 151 };
            assert_eq!(w.get(&(mirror(c.from), other)), Some(&c.weight), "{c:?} has no mirror image");
        }
    }
    let cfgfile = tmp("mutation").with_extension("toml");
    std::fs::write(&cfgfile, "[coevolution]\nvariation = \"mutation\"\n").unwrap();
    for g in hall_genomes("mutation", &["--config", cfgfile.to_str().unwrap()]) {
        assert!(reads(&g) < 30, "a mutation network of 4 generations reads {} inputs", reads(&g));
    }
    std::fs::remove_file(cfgfile).ok();
}

#[test]
fn the_hidden_and_recurrent_kinds_evolve_mirrored_hidden_pairs() {
    use ctf_evo::evolve::mirror::is_mirrored;
    for (kind, self_loops) in [("hidden", false), ("recurrent", true)] {
        let cfgfile = tmp(kind).with_extension("toml");
        std::fs::write(&cfgfile, format!("[coevolution]\nnetwork = \"{kind}\"\nhidden_rate = 1.0\n")).unwrap();
        let hall = hall_genomes(kind, &["--config", cfgfile.to_str().unwrap()]);
        assert!(hall.iter().any(|g| g.hidden >= 2), "{kind}: no champion has a hidden pair");
        for g in &hall {
            assert!(g.hidden.is_multiple_of(2) && is_mirrored(g), "{kind}: {g:?}");
            let loops = g.connections.iter().any(|c| c.from == c.to);
            assert!(!loops || self_loops, "{kind}: a self-connection");
        }
        assert_eq!(hall.iter().any(|g| g.connections.iter().any(|c| c.from == c.to)), self_loops, "{kind}");
        std::fs::remove_file(cfgfile).ok();
    }
}

#[test]
fn paper_and_coevolution_configs_are_checked() {
    let d = tmp("badcfg");
    let f = d.with_extension("toml");
    for (text, want) in [
        ("[evolve]\nmethod = \"sideways\"\n", "unknown variant `sideways`"),
        ("[coevolution]\nprogress_games = 3\n", "coevolution.progress_games = 3 must be even"),
        ("[coevolution]\nchampion = \"best\"\n", "unknown variant `best`"),
        ("[coevolution]\npeers = 0\n", "coevolution.peers = 0"),
        ("[coevolution]\ngenerated_mazes = 65\n", "coevolution.generated_mazes = 65 is out of range"),
        ("[coevolution]\nnetwork = \"deep\"\n", "unknown variant `deep`"),
        ("[coevolution]\nmaze_shapes = \"round\"\n", "unknown variant `round`"),
        ("[coevolution]\nhidden_rate = 1.5\n", "coevolution.hidden_rate = 1.5 is out of range"),
        ("[coevolution]\nrole_rate = -0.1\n", "coevolution.role_rate = -0.1 is out of range"),
        (
            "[coevolution]\nrole_rate = 0.2\nvariation = \"mutation\"\n",
            "coevolution.role_rate = 0.2 needs coevolution.variation = \"sector\"",
        ),
        (
            "[coevolution]\nnetwork = \"recurrent\"\nvariation = \"mutation\"\n",
            "coevolution.network = \"recurrent\" needs coevolution.variation = \"sector\"",
        ),
        (
            "[coevolution]\nnetwork = \"hidden\"\n[evolve]\ninitial_hidden_max = 0\n[net]\nmax_hidden = 1\n",
            "needs net.max_hidden of at least 2",
        ),
    ] {
        std::fs::write(&f, text).unwrap();
        let o = evolve(&d, &["--config", f.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(want), "{text}: {err}");
        assert!(!d.exists());
    }
    let o = evolve(&d, &["--method", "sideways"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("evolve.method = \"sideways\""));
    assert_eq!(Config::default().evolve.method, Method::Coevolution);
    std::fs::remove_file(f).ok();
}
