//! The step-at-a-time games behind the Python environments (src/vecenv.rs): a driven side given kb's
//! commands plays the CLI's game bit for bit; thread counts and SIMD paths do not change a game;
//! autoreset begins the right episodes; bad input changes nothing.

use ctf_evo::backend::{cpu::CpuBackend, Backend};
use ctf_evo::config::{Config, ValidConfig};
use ctf_evo::control::kb;
use ctf_evo::fixed::VAL_ONE;
use ctf_evo::game::{Batch, Controller, GameSpec, RUNNING};
use ctf_evo::lanes::SimdPath;
use ctf_evo::net::{Genome, N_READINGS};
use ctf_evo::rng::derive;
use ctf_evo::vecenv::{command_q12, reward, Events, Obs, Options, Side, VecGames};
use ctf_evo::world;
use std::sync::Arc;

fn config(team_size: u32, max_steps: u32) -> ValidConfig {
    let mut c = Config::default();
    c.game.team_size = team_size;
    c.game.max_steps = max_steps;
    c.validated().unwrap()
}

fn opts(seed: u64, threads: Option<usize>, path: SimdPath, autoreset: bool) -> Options {
    Options { seed, threads, path, autoreset, shaping: 0.0 }
}

/// The step's output arrays for `n` games.
struct Out {
    outcome: Vec<u8>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    restarted: Vec<bool>,
    goal_dist: Vec<f32>,
    reward: Vec<f32>,
}

impl Out {
    fn new(n: usize) -> Out {
        Out {
            outcome: vec![9; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
            restarted: vec![false; n],
            goal_dist: vec![0.0; 2 * n],
            reward: vec![0.0; 2 * n],
        }
    }
    fn events(&mut self) -> Events<'_> {
        Events {
            outcome: &mut self.outcome,
            terminated: &mut self.terminated,
            truncated: &mut self.truncated,
            restarted: &mut self.restarted,
            goal_dist: &mut self.goal_dist,
            reward: &mut self.reward,
        }
    }
}

/// kb's commands from Q12 readings, as the actions a driven side takes (exact: q/4096 rounds back to q).
fn kb_actions(obs: &[i32]) -> Vec<f32> {
    obs.chunks(N_READINGS)
        .flat_map(|r| {
            let (l, rt) = kb(r);
            [l as f32 / VAL_ONE as f32, rt as f32 / VAL_ONE as f32]
        })
        .collect()
}

/// What `ctf play` plays: `games` games of `world` from `seed`.
fn cli_batch(cfg: &ValidConfig, w: &world::World, red: Controller, green: Controller, games: u64, seed: u64) -> Batch {
    let specs: Vec<GameSpec> = (0..games)
        .map(|i| GameSpec { world: 0, start_seed: derive(seed, i), red: red.clone(), green: green.clone() })
        .collect();
    let mut b = Batch::new(cfg, std::slice::from_ref(w), &specs).unwrap();
    CpuBackend::new(Some(1)).unwrap().play(&mut b).unwrap();
    b
}

/// Step every game with kb's commands for the driven robots until all have ended (no autoreset).
fn play_driven(env: &mut VecGames, seed: u64) -> usize {
    let (n, r) = (env.games(), env.driven_robots());
    let mut obs = vec![0i32; n * r * N_READINGS];
    let mut out = Out::new(n);
    env.reset(seed, Obs::Q12(&mut obs)).unwrap();
    let mut steps = 0;
    while env.batch().games.iter().any(|g| g.outcome == RUNNING) {
        let acts = kb_actions(&obs);
        env.step(&acts, Obs::Q12(&mut obs), out.events()).unwrap();
        steps += 1;
    }
    steps
}

#[test]
fn a_driven_side_given_kb_commands_plays_the_cli_game() {
    let w = world::resolve("06").unwrap();
    let green = Controller::Net(Arc::new(Genome::random_default(3)));
    for (k, path) in [(1, SimdPath::Scalar), (3, SimdPath::best())] {
        let cfg = config(k, 250);
        let want = cli_batch(&cfg, &w, Controller::Kb, green.clone(), 12, 11);
        for sides in [[Side::Driven, Side::Engine(green.clone())], [Side::Engine(Controller::Kb), Side::Driven]] {
            let swapped = matches!(sides[0], Side::Engine(_));
            let mut env = VecGames::new(cfg.clone(), w.clone(), sides, 12, opts(0, Some(2), path, false)).unwrap();
            let steps = play_driven(&mut env, 11);
            if swapped {
                // kb on both sides when green is driven: compare with the CLI's kb-vs-kb games
                let want = cli_batch(&cfg, &w, Controller::Kb, Controller::Kb, 12, 11);
                assert_eq!(env.results(), want.results(), "team size {k}, {path}, green driven");
                assert_eq!(env.batch().robots, want.robots);
            } else {
                assert_eq!(env.results(), want.results(), "team size {k}, {path}, red driven");
                assert_eq!(env.batch().robots, want.robots);
                assert_eq!(env.batch().activations, want.activations, "the engine side's network state");
            }
            assert_eq!(steps as u32, env.results().iter().map(|r| r.steps).max().unwrap());
        }
    }
}

#[test]
fn thread_counts_and_simd_paths_do_not_change_a_game() {
    let w = world::resolve("03").unwrap();
    let cfg = config(2, 120);
    let mut hashes = vec![];
    for path in SimdPath::available_paths() {
        for threads in [Some(1), Some(3), None] {
            let sides = [Side::Driven, Side::Engine(Controller::Kb)];
            let mut env = VecGames::new(cfg.clone(), w.clone(), sides, 9, opts(5, threads, path, true)).unwrap();
            let mut obs = vec![0f32; 9 * 2 * N_READINGS];
            let mut out = Out::new(9);
            env.reset(5, Obs::Unit(&mut obs)).unwrap();
            // actions from a fixed pattern of the readings, so that they depend on the games' states
            for t in 0..300usize {
                let acts: Vec<f32> = obs
                    .chunks(N_READINGS)
                    .flat_map(|r| [r[t % N_READINGS] * 2.0 - 1.0, 1.0 - r[(7 * t) % N_READINGS]])
                    .collect();
                env.step(&acts, Obs::Unit(&mut obs), out.events()).unwrap();
            }
            let obs_bits: Vec<u32> = obs.iter().map(|v| v.to_bits()).collect();
            hashes.push((env.batch().state_hash(), env.episodes().to_vec(), obs_bits, out.goal_dist.clone()));
        }
    }
    assert!(hashes[0].1.iter().any(|&e| e >= 2), "games went through several episodes: {:?}", hashes[0].1);
    for h in &hashes[1..] {
        assert!(h == &hashes[0], "a thread count or SIMD path changed the games");
    }
}

#[test]
fn autoreset_begins_episode_e_of_game_i_from_seed_e_n_plus_i() {
    let w = world::resolve("01").unwrap();
    let cfg = config(1, 40);
    let n = 4;
    let sides = [Side::Driven, Side::Engine(Controller::Idle)];
    let mut env = VecGames::new(cfg.clone(), w.clone(), sides, n, opts(0, Some(1), SimdPath::Scalar, true)).unwrap();
    let mut obs = vec![0i32; n * N_READINGS];
    let mut out = Out::new(n);
    env.reset(21, Obs::Q12(&mut obs)).unwrap();
    let idle = vec![0f32; 2 * n];
    for _ in 0..40 {
        env.step(&idle, Obs::Q12(&mut obs), out.events()).unwrap();
        assert!(out.restarted.iter().all(|r| !r));
    }
    // idle robots never capture: every game ended at the step limit
    assert!(out.truncated.iter().all(|&t| t) && out.terminated.iter().all(|&t| !t));
    assert!(out.outcome.iter().all(|&o| o == 3), "a draw at the limit: {:?}", out.outcome);
    env.step(&idle, Obs::Q12(&mut obs), out.events()).unwrap();
    assert!(out.restarted.iter().all(|&r| r) && out.outcome.iter().all(|&o| o == 0));
    assert_eq!(env.episodes(), &[1, 1, 1, 1]);
    // episode 1 of game i is the CLI's game n + i from the same seed, readings included
    let specs: Vec<GameSpec> = (0..2 * n as u64)
        .map(|i| GameSpec { world: 0, start_seed: derive(21, i), red: Controller::Idle, green: Controller::Idle })
        .collect();
    let fresh = Batch::new(&cfg, std::slice::from_ref(&w), &specs).unwrap();
    assert_eq!(env.batch().robots[..], fresh.robots[2 * n..]);
    let mut again = VecGames::new(
        cfg,
        w,
        [Side::Driven, Side::Engine(Controller::Idle)],
        2 * n,
        opts(0, Some(1), SimdPath::Scalar, false),
    )
    .unwrap();
    let mut obs2 = vec![0i32; 2 * n * N_READINGS];
    again.reset(21, Obs::Q12(&mut obs2)).unwrap();
    assert_eq!(obs[..], obs2[n * N_READINGS..]);
}

#[test]
fn a_capture_terminates_and_the_limit_truncates() {
    let w = world::resolve("06").unwrap();
    let cfg = config(1, 400);
    let sides = [Side::Driven, Side::Engine(Controller::Idle)];
    let mut env = VecGames::new(cfg, w, sides, 16, opts(0, Some(2), SimdPath::best(), false)).unwrap();
    let mut obs = vec![0i32; 16 * N_READINGS];
    let mut out = Out::new(16);
    env.reset(2, Obs::Q12(&mut obs)).unwrap();
    let mut ended: [Option<(u32, bool, u8)>; 16] = [None; 16];
    let mut total = [0f32; 32];
    for step in 1..=400u32 {
        env.step(&kb_actions(&obs), Obs::Q12(&mut obs), out.events()).unwrap();
        for (t, r) in total.iter_mut().zip(&out.reward) {
            *t += r;
        }
        for (i, e) in ended.iter_mut().enumerate() {
            if (out.terminated[i] || out.truncated[i]) && e.is_none() {
                assert!(!(out.terminated[i] && out.truncated[i]));
                *e = Some((step, out.terminated[i], out.outcome[i]));
            } else if e.is_some() {
                assert!(!out.terminated[i] && !out.truncated[i], "an ended game reports its end once");
            }
        }
    }
    let results = env.results();
    let mut captures = 0;
    for (i, e) in ended.iter().enumerate() {
        let (step, terminated, outcome) = e.expect("every game ended by the limit");
        assert_eq!(step, results[i].steps);
        assert_eq!(terminated, results[i].capture_step.is_some(), "game {i}");
        // kb against idle robots: red wins when it captures, a draw at the limit
        assert_eq!(outcome, if terminated { 1 } else { 3 });
        captures += terminated as usize;
        // without shaping, the rewards are the capture: +1 to the winner, −1 to the captured
        assert_eq!([total[2 * i], total[2 * i + 1]], if terminated { [1.0, -1.0] } else { [0.0, 0.0] });
    }
    assert!(captures >= 4, "kb captured against idle robots in {captures} of 16 games");
}

#[test]
fn goal_distance_and_readings_as_unit_floats_match_the_state() {
    let w = world::resolve("02").unwrap();
    let cfg = config(2, 100);
    let sides = [Side::Driven, Side::Driven];
    let mut a = VecGames::new(cfg.clone(), w.clone(), sides.clone(), 3, opts(0, None, SimdPath::Scalar, true)).unwrap();
    let mut b = VecGames::new(cfg, w, sides, 3, opts(0, None, SimdPath::Scalar, true)).unwrap();
    let (mut q, mut f) = (vec![0i32; 3 * 4 * N_READINGS], vec![0f32; 3 * 4 * N_READINGS]);
    a.reset(4, Obs::Q12(&mut q)).unwrap();
    b.reset(4, Obs::Unit(&mut f)).unwrap();
    let (mut oa, mut ob) = (Out::new(3), Out::new(3));
    for t in 0..30 {
        let acts: Vec<f32> = (0..3 * 4 * 2).map(|j| ((j * 7 + t * 3) % 11) as f32 / 5.0 - 1.0).collect();
        a.step(&acts, Obs::Q12(&mut q), oa.events()).unwrap();
        b.step(&acts, Obs::Unit(&mut f), ob.events()).unwrap();
        for (x, y) in q.iter().zip(&f) {
            assert!((0..=VAL_ONE).contains(x));
            assert_eq!(*x as f32 / VAL_ONE as f32, *y);
        }
        assert_eq!(oa.goal_dist, ob.goal_dist);
    }
    // team t's distance: its nearest robot to the centre of the goal it attacks (team 1 − t's)
    let batch = a.batch();
    for g in 0..3 {
        for t in 0..2 {
            let game = &batch.games[g];
            let unit = (1 << ctf_evo::fixed::POS_SHIFT) as f64;
            let d = batch.robots[g * 4 + 2 * t..g * 4 + 2 * t + 2]
                .iter()
                .map(|r| ((r.x - game.goal_x[1 - t]) as f64).hypot((r.y - game.goal_y[1 - t]) as f64) / unit)
                .fold(f64::INFINITY, f64::min);
            assert!((oa.goal_dist[2 * g + t] as f64 - d).abs() < 1e-3, "game {g} team {t}");
        }
    }
}

#[test]
fn commands_round_to_q12_and_saturate_outside_the_unit_range() {
    assert_eq!(command_q12(0.5), (2048, false));
    assert_eq!(command_q12(-1.0), (-4096, false));
    assert_eq!(command_q12(1.0 / 8192.0), (1, false), "halves round away from zero");
    assert_eq!(command_q12(1.5), (4096, true));
    assert_eq!(command_q12(-7.0), (-4096, true));
    assert_eq!(command_q12(f32::INFINITY), (4096, true));
    // a driven robot commanding beyond ±1 marks its team saturated, as a network's output does
    let w = world::resolve("01").unwrap();
    let mut env =
        VecGames::new(config(1, 50), w, [Side::Driven, Side::Driven], 2, opts(0, Some(1), SimdPath::Scalar, false))
            .unwrap();
    let mut obs = vec![0f32; 2 * 2 * N_READINGS];
    let mut out = Out::new(2);
    env.reset(1, Obs::Unit(&mut obs)).unwrap();
    for _ in 0..50 {
        env.step(&[0.0, 0.0, 2.0, 0.0, 0.3, 0.3, 0.2, 0.2], Obs::Unit(&mut obs), out.events()).unwrap();
    }
    let r = env.results();
    assert!(!r[0].red.saturated && r[0].green.saturated);
    assert!(!r[1].red.saturated && !r[1].green.saturated);
}

#[test]
fn bad_input_is_refused_and_changes_nothing() {
    let w = world::resolve("01").unwrap();
    let mut env = VecGames::new(
        config(2, 50),
        w.clone(),
        [Side::Driven, Side::Engine(Controller::Kb)],
        3,
        opts(0, Some(1), SimdPath::Scalar, true),
    )
    .unwrap();
    let mut obs = vec![0f32; 3 * 2 * N_READINGS];
    let mut out = Out::new(3);
    env.reset(8, Obs::Unit(&mut obs)).unwrap();
    let (before, obs_before) = (env.batch().state_hash(), obs.clone());
    let mut acts = vec![0.25f32; 3 * 2 * 2];
    acts[7] = f32::NAN;
    let e = env.step(&acts, Obs::Unit(&mut obs), out.events()).unwrap_err().to_string();
    assert!(e.contains("NaN") && e.contains("value 7") && e.contains("game 1"), "{e}");
    let e = env.step(&acts[..10], Obs::Unit(&mut obs), out.events()).unwrap_err().to_string();
    assert!(e.contains("expected 3 games × 2 robots × 2"), "{e}");
    let e = env.step(&[0.0; 12], Obs::Unit(&mut obs[..10]), out.events()).unwrap_err().to_string();
    assert!(e.contains("observations: 10 values"), "{e}");
    let mut short = Out::new(2);
    let e = env.step(&[0.0; 12], Obs::Unit(&mut obs), short.events()).unwrap_err().to_string();
    assert!(e.contains("outcome: 2 values, expected 3"), "{e}");
    assert_eq!(env.batch().state_hash(), before);
    assert_eq!(obs, obs_before);
    assert_eq!(out.outcome, vec![9; 3], "nothing was written");
    let cfg = config(1, 50);
    let e =
        VecGames::new(cfg.clone(), w.clone(), [Side::Driven, Side::Driven], 0, opts(0, None, SimdPath::Scalar, true));
    assert!(e.err().unwrap().to_string().contains("at least one game"));
    let e = VecGames::new(cfg, w, [Side::Driven, Side::Driven], 1, opts(0, Some(0), SimdPath::Scalar, true));
    assert!(e.err().unwrap().to_string().contains("threads must be at least 1"));
}

#[test]
fn the_default_reward() {
    let (before, after) = ([5.0, 4.0], [4.5, 4.25]);
    assert_eq!(reward(0, false, false, before, after, 0.0), [0.0, 0.0]);
    assert_eq!(reward(0, false, false, before, after, 2.0), [1.0, -0.5], "shaping × how much nearer");
    assert_eq!(reward(1, true, false, before, after, 0.0), [1.0, -1.0]);
    assert_eq!(reward(2, true, false, before, after, 0.0), [-1.0, 1.0]);
    assert_eq!(reward(3, true, false, before, after, 0.0), [0.0, 0.0], "both captured at once: a draw");
    assert_eq!(reward(3, false, false, before, after, 0.0), [0.0, 0.0], "the step limit");
    assert_eq!(reward(1, true, true, before, after, 2.0), [0.0, 0.0], "a restart makes no move");
    // shaping's terms over an episode add up to how much nearer the team came from its start
    let w = world::resolve("06").unwrap();
    let opts = Options { seed: 0, threads: Some(1), path: SimdPath::Scalar, autoreset: false, shaping: 0.25 };
    let mut env = VecGames::new(config(1, 80), w, [Side::Driven, Side::Engine(Controller::Idle)], 2, opts).unwrap();
    let mut obs = vec![0i32; 2 * N_READINGS];
    let mut out = Out::new(2);
    env.reset(3, Obs::Q12(&mut obs)).unwrap();
    let start = env.goal_dist();
    let mut total = [0f64; 4];
    for _ in 0..80 {
        env.step(&kb_actions(&obs), Obs::Q12(&mut obs), out.events()).unwrap();
        for (t, r) in total.iter_mut().zip(&out.reward) {
            *t += *r as f64;
        }
    }
    let end = env.goal_dist();
    for g in 0..2 {
        let captured = env.results()[g].capture_step.is_some() as i32 as f64;
        let want = 0.25 * (start[g][0] - end[g][0]) as f64 + captured;
        assert!((total[2 * g] - want).abs() < 1e-3, "game {g}: {} vs {want}", total[2 * g]);
    }
}

#[test]
fn an_oracle_opponent_follows_the_goals_of_each_new_episode() {
    // the oracle's distance field is made for a game's goals: after an autoreset it must follow the new
    // episode's, so that episode 1 of game i plays as the CLI's game n + i does
    let w = world::resolve("04").unwrap();
    let cfg = config(3, 60);
    let n = 4;
    let sides = [Side::Driven, Side::Engine(Controller::Oracle)];
    let mut env = VecGames::new(cfg.clone(), w.clone(), sides, n, opts(0, Some(1), SimdPath::Scalar, true)).unwrap();
    let mut obs = vec![0i32; n * 3 * N_READINGS];
    let mut out = Out::new(n);
    env.reset(5, Obs::Q12(&mut obs)).unwrap();
    let idle = vec![0f32; 2 * 3 * n];
    for _ in 0..61 {
        env.step(&idle, Obs::Q12(&mut obs), out.events()).unwrap();
    }
    assert!(out.restarted.iter().all(|&r| r), "every game ended at the limit and began again");
    for _ in 0..50 {
        env.step(&idle, Obs::Q12(&mut obs), out.events()).unwrap();
    }
    let specs: Vec<GameSpec> = (0..2 * n as u64)
        .map(|i| GameSpec { world: 0, start_seed: derive(5, i), red: Controller::Idle, green: Controller::Oracle })
        .collect();
    let mut fresh = Batch::new(&cfg, std::slice::from_ref(&w), &specs).unwrap();
    CpuBackend::new(Some(1)).unwrap().play_steps(&mut fresh, 50).unwrap();
    // a game the oracle won within the 50 steps has begun its next episode; the others are mid-game
    let mut compared = 0;
    for i in 0..n {
        let (ours, theirs) = (&env.batch().robots[6 * i..6 * i + 6], &fresh.robots[6 * (n + i)..6 * (n + i) + 6]);
        if fresh.games[n + i].outcome == RUNNING {
            assert_eq!(ours, theirs, "game {i}, episode 1");
            assert!(theirs[3..].iter().any(|r| (r.x, r.y) != (r.start_x, r.start_y)), "the oracle moved");
            compared += 1;
        } else {
            assert_eq!(env.episodes()[i], 2, "game {i} won in episode 1 and began again");
        }
    }
    assert!(compared >= 2, "{compared} games compared");
}
