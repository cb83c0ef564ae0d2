//! The rules of the game (docs/DESIGN.md, "The game"): seeded starts, collision refusal and its order independence,
//! capture, draws, stuck and saturation flags, distance records.

use ctf_evo::backend::cpu::CpuBackend;
use ctf_evo::backend::Backend;
use ctf_evo::config::Config;
use ctf_evo::fixed::{pos_to_f64, to_pos};
use ctf_evo::game::{circle_hits_wall, Batch, Controller, GameSpec, Robot, RUNNING};
use ctf_evo::net::{Connection, Genome, BIAS, N_INPUTS};
use ctf_evo::result::{TeamResult, Winner};
use ctf_evo::start::make_start;
use ctf_evo::step::{split_games, step_game};
use ctf_evo::world::{self, World};
use std::sync::Arc;

fn dist(a: (f64, f64), b: (f64, f64)) -> f64 {
    ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt()
}

#[test]
fn starts_respect_every_placement_rule() {
    let mut worlds = world::training_worlds();
    worlds.push(world::evaluation_world());
    for team_size in [1u32, 3, 8] {
        let mut cfg = Config::default();
        cfg.game.team_size = team_size;
        for w in &worlds {
            let d = w.min_competence_distance();
            for seed in 0..60 {
                let s = make_start(w, &cfg.game, seed).unwrap();
                assert_eq!(s, make_start(w, &cfg.game, seed).unwrap(), "same seed, same start");
                let g: Vec<(f64, f64)> = s.goals.iter().map(|&(x, y)| (pos_to_f64(x), pos_to_f64(y))).collect();
                assert!(dist(g[0], g[1]) >= d - 1e-3, "{}: goals {:?} closer than D = {d}", w.name, g);
                let r: Vec<(f64, f64)> = s.robots.iter().map(|&(x, y, _)| (pos_to_f64(x), pos_to_f64(y))).collect();
                assert_eq!(r.len(), 2 * team_size as usize);
                for (i, &a) in r.iter().enumerate() {
                    for &gp in &g {
                        assert!(dist(a, gp) >= 2.0 - 1e-3, "{} seed {seed}: robot {i} within 2 of a goal", w.name);
                    }
                    for &b in &r[i + 1..] {
                        assert!(dist(a, b) >= 0.7, "{} seed {seed}: robots overlap", w.name);
                    }
                    // no wall within the radius (checked in f64 against the cells)
                    for y in 0..w.height {
                        for x in 0..w.width {
                            if w.cells[y * w.width + x] != 0 {
                                let cx = a.0.clamp(x as f64, x as f64 + 1.0);
                                let cy = a.1.clamp(y as f64, y as f64 + 1.0);
                                assert!(dist(a, (cx, cy)) >= 0.35, "{} seed {seed}: robot {i} in a wall", w.name);
                            }
                        }
                    }
                    assert!(
                        a.0 >= 0.35 && a.1 >= 0.35 && a.0 <= w.width as f64 - 0.35 && a.1 <= w.height as f64 - 0.35
                    );
                }
            }
            assert_ne!(make_start(w, &cfg.game, 1).unwrap(), make_start(w, &cfg.game, 2).unwrap());
        }
    }
}

#[test]
fn impossible_start_is_an_error_not_a_hang() {
    // a long thin world: 6 high, goals must be 20 apart, 8 v 8 robots cannot all fit 2 units from them
    let text = format!("{}\n", ".".repeat(40)).repeat(6);
    let w = World::parse(text.as_bytes(), "thin", "thin").unwrap();
    let mut cfg = Config::default();
    cfg.game.team_size = 8;
    cfg.game.start_goal_clearance = 16.0;
    let e = make_start(&w, &cfg.game, 1).unwrap_err().to_string();
    assert!(e.contains("cannot place"), "{e}");
}

#[test]
fn the_widest_world_places_its_goals_d_apart_and_plays() {
    // 256 wide (the largest side a world may have): D = 128, whose square in Q10 does not fit an i32
    let w = World::parse(format!("{}\n", ".".repeat(256)).repeat(40).as_bytes(), "wide", "wide").unwrap();
    let mut cfg = Config::default();
    cfg.game.max_steps = 200;
    for seed in 0..20 {
        let s = make_start(&w, &cfg.game, seed).unwrap();
        let g: Vec<(f64, f64)> = s.goals.iter().map(|&(x, y)| (pos_to_f64(x), pos_to_f64(y))).collect();
        assert!(dist(g[0], g[1]) >= w.min_competence_distance() - 1e-3, "seed {seed}: goals {g:?}");
    }
    let mut b = one_game(&cfg, &w, Controller::Kb, Controller::Kb);
    CpuBackend::new(None).unwrap().play(&mut b).unwrap();
    assert!(b.results()[0].steps >= 1);
}

fn genome(left_bias: i32, right_bias: i32) -> Arc<Genome> {
    Arc::new(Genome {
        hidden: 0,
        connections: vec![
            Connection { from: BIAS as u32, to: N_INPUTS as u32, weight: left_bias },
            Connection { from: BIAS as u32, to: N_INPUTS as u32 + 1, weight: right_bias },
        ],
    })
}

/// Step every game one step at a time and check after each step that nothing overlaps and nobody moved
/// faster than the wheels allow.
#[test]
fn robots_never_overlap_walls_goals_or_each_other() {
    let mut worlds = world::training_worlds();
    worlds.push(world::evaluation_world());
    for team_size in [1u32, 3, 5, 8] {
        let mut cfg = Config::default();
        cfg.game.team_size = team_size;
        cfg.game.max_steps = 300;
        let specs: Vec<GameSpec> = (0..worlds.len() * 6)
            .map(|i| {
                let c = |j: usize| match (i + j) % 3 {
                    0 => Controller::Kb,
                    1 => Controller::Net(Arc::new(Genome::random_default(i as u64 * 7 + j as u64))),
                    _ => Controller::Net(genome(4096, 3000)), // full speed in circles: hits everything
                };
                GameSpec { world: i % worlds.len(), start_seed: i as u64, red: c(0), green: c(1) }
            })
            .collect();
        let mut batch = Batch::new(&cfg.validated().unwrap(), &worlds, &specs).unwrap();
        let p = batch.params;
        let max_move = pos_to_f64(p.wheel_speed) + 1e-3;
        let (sh, mut parts) = split_games(&mut batch, None);
        for (g, robots, acts) in parts.iter_mut() {
            let wh = sh.worlds[g.world as usize];
            while g.outcome == RUNNING {
                let before: Vec<Robot> = robots.to_vec();
                step_game(&sh, g, robots, acts, None);
                for (i, r) in robots.iter().enumerate() {
                    let (x, y) = (r.x >> 6, r.y >> 6);
                    assert!(
                        !circle_hits_wall(sh.cells, &wh, x, y, p.robot_radius),
                        "robot in a wall at step {}",
                        g.step
                    );
                    for t in 0..2 {
                        let gd = dist(
                            (pos_to_f64(r.x), pos_to_f64(r.y)),
                            (pos_to_f64(g.goal_x[t]), pos_to_f64(g.goal_y[t])),
                        );
                        assert!(gd >= 0.7 - 2e-3, "robot overlaps a goal: {gd}");
                    }
                    for o in &robots[i + 1..] {
                        let rd = dist((pos_to_f64(r.x), pos_to_f64(r.y)), (pos_to_f64(o.x), pos_to_f64(o.y)));
                        assert!(rd >= 0.7 - 2e-3, "robots overlap: {rd} at step {}", g.step);
                    }
                    let moved =
                        dist((pos_to_f64(r.x), pos_to_f64(r.y)), (pos_to_f64(before[i].x), pos_to_f64(before[i].y)));
                    assert!(moved <= max_move, "moved {moved} in one step");
                }
            }
        }
    }
}

fn one_game(cfg: &Config, w: &World, red: Controller, green: Controller) -> Batch {
    Batch::new(&cfg.validated().unwrap(), std::slice::from_ref(w), &[GameSpec { world: 0, start_seed: 3, red, green }])
        .unwrap()
}

fn arena() -> World {
    world::resolve("01").unwrap()
}

#[test]
fn head_on_moves_are_both_refused_and_rotation_still_applies() {
    let mut cfg = Config::default();
    cfg.game.team_size = 1;
    // both turn slightly while driving forward: left 1.0, right 0.9
    let mut b = one_game(&cfg, &arena(), Controller::Net(genome(4096, 3686)), Controller::Net(genome(4096, 3686)));
    // red at (5, 9) facing +x, green at (5.8, 9) facing -x: 0.8 apart, each step would close 0.15
    let (y, h_east, h_west) = (to_pos(9.0), 0, 32768);
    b.robots[0] = Robot {
        x: to_pos(5.0),
        y,
        heading: h_east,
        start_x: to_pos(5.0),
        start_y: y,
        anchor_x: to_pos(5.0),
        anchor_y: y,
        ..b.robots[0]
    };
    b.robots[1] = Robot {
        x: to_pos(5.8),
        y,
        heading: h_west,
        start_x: to_pos(5.8),
        start_y: y,
        anchor_x: to_pos(5.8),
        anchor_y: y,
        ..b.robots[1]
    };
    CpuBackend::new(Some(1)).unwrap().play_steps(&mut b, 1).unwrap();
    assert_eq!((b.robots[0].x, b.robots[1].x), (to_pos(5.0), to_pos(5.8)), "both moves refused");
    assert!(b.robots[0].heading != h_east && b.robots[1].heading != h_west, "rotation applies");
    // mirror symmetry: the two turned by the same amount
    assert_eq!((b.robots[0].heading - h_east + 65536) % 65536, (b.robots[1].heading - h_west + 65536) % 65536);
}

#[test]
fn relabelling_robots_of_a_team_relabels_the_result() {
    let cfg = Config::default();
    let w = world::resolve("06").unwrap();
    let mut a = one_game(&cfg, &w, Controller::Kb, Controller::Kb);
    let mut b = a.clone();
    b.robots.swap(0, 2);
    b.robots.swap(3, 4);
    let be = CpuBackend::new(Some(1)).unwrap();
    be.play(&mut a).unwrap();
    be.play(&mut b).unwrap();
    assert_eq!(a.games, b.games);
    b.robots.swap(0, 2);
    b.robots.swap(3, 4);
    assert_eq!(a.robots, b.robots, "the order robots are processed in changes nothing");
}

#[test]
fn capture_win_and_simultaneous_capture_draw() {
    let mut cfg = Config::default();
    cfg.game.team_size = 1;
    let be = CpuBackend::new(Some(1)).unwrap();
    // red parked 0.9 from the green goal: red wins at step 1
    let mut b = one_game(&cfg, &arena(), Controller::Idle, Controller::Idle);
    let (gx, gy) = (b.games[0].goal_x[1], b.games[0].goal_y[1]);
    b.robots[0].x = gx + to_pos(0.9);
    b.robots[0].y = gy;
    if circle_hits_wall(&b.cells, &b.worlds[0], b.robots[0].x >> 6, b.robots[0].y >> 6, b.params.robot_radius) {
        b.robots[0].x = gx - to_pos(0.9);
    }
    be.play(&mut b).unwrap();
    let r = &b.results()[0];
    assert_eq!(
        (r.outcome, r.capture_step, r.red.result, r.green.result),
        (Winner::Red, Some(1), TeamResult::Win, TeamResult::Loss)
    );
    // both parked at the opponent goals: a draw at step 1
    let mut b = one_game(&cfg, &arena(), Controller::Idle, Controller::Idle);
    for t in 0..2 {
        let (gx, gy) = (b.games[0].goal_x[1 - t], b.games[0].goal_y[1 - t]);
        b.robots[t].x = if gx > to_pos(12.0) { gx - to_pos(0.9) } else { gx + to_pos(0.9) };
        b.robots[t].y = gy;
    }
    be.play(&mut b).unwrap();
    let r = &b.results()[0];
    assert_eq!((r.outcome, r.capture_step, r.steps, r.red.result), (Winner::Draw, None, 1, TeamResult::Draw));
}

#[test]
fn idle_teams_draw_at_the_limit_and_are_stuck() {
    let mut cfg = Config::default();
    cfg.game.max_steps = 120;
    let mut b = one_game(&cfg, &world::resolve("07").unwrap(), Controller::Idle, Controller::Idle);
    CpuBackend::new(None).unwrap().play(&mut b).unwrap();
    let r = &b.results()[0];
    assert_eq!((r.outcome, r.capture_step, r.steps), (Winner::Draw, None, 120));
    assert!(r.red.stuck && r.green.stuck && !r.red.saturated);
    assert_eq!(r.red.distance, 0.0);
}

#[test]
fn saturation_and_distance_records() {
    let mut cfg = Config::default();
    cfg.game.team_size = 1;
    cfg.game.max_steps = 40;
    // red drives straight at full speed (left = right = 1.0, not saturated); green asks for 2.0
    let mut b = one_game(&cfg, &arena(), Controller::Net(genome(4096, 4096)), Controller::Net(genome(8192, 8192)));
    // put red in the open, facing +x, with 40 · 0.08 = 3.2 units of free way ahead
    let (x, y) = (to_pos(4.0), to_pos(9.0));
    b.robots[0] = Robot { x, y, heading: 0, start_x: x, start_y: y, anchor_x: x, anchor_y: y, ..b.robots[0] };
    let blocked = b.games[0]
        .goal_y
        .iter()
        .zip(b.games[0].goal_x.iter())
        .any(|(&gy, &gx)| (pos_to_f64(gy) - 9.0).abs() < 1.2 && pos_to_f64(gx) > 3.0 && pos_to_f64(gx) < 8.0);
    CpuBackend::new(None).unwrap().play(&mut b).unwrap();
    let r = &b.results()[0];
    assert!(!r.red.saturated && r.green.saturated);
    if !blocked {
        assert!((r.red.distance - 3.2).abs() < 0.02, "red reached {}", r.red.distance);
        assert!(!r.red.stuck);
    }
    assert!(r.green.distance <= 3.2 + 0.02);
}

/// `approach` (the closest a team came to the opponent goal) is a measurement: the start distance for a
/// team that never moves, at most the capture radius for the winner, never more than the start's.
#[test]
fn approach_records_the_closest_a_team_came_to_the_opponent_goal() {
    let cfg = Config::default();
    let w = arena();
    let specs: Vec<GameSpec> =
        (0..40).map(|i| GameSpec { world: 0, start_seed: i, red: Controller::Kb, green: Controller::Idle }).collect();
    let mut b = Batch::new(&cfg.validated().unwrap(), std::slice::from_ref(&w), &specs).unwrap();
    let k = cfg.game.team_size as usize;
    // the start distance of each team: its robots' nearest to the opponent goal
    let start: Vec<[f64; 2]> = b
        .games
        .iter()
        .zip(b.robots.chunks_exact(2 * k))
        .map(|(g, rs)| {
            let near = |t: usize| {
                rs[t * k..(t + 1) * k]
                    .iter()
                    .map(|r| pos_to_f64(r.x - g.goal_x[1 - t]).hypot(pos_to_f64(r.y - g.goal_y[1 - t])))
                    .fold(f64::INFINITY, f64::min)
            };
            [near(0), near(1)]
        })
        .collect();
    CpuBackend::new(None).unwrap().play(&mut b).unwrap();
    let mut wins = 0;
    for (r, s) in b.results().iter().zip(&start) {
        // Q6 truncation of each coordinate: within 2/64 units of the exact distance
        assert!((r.green.approach - s[1]).abs() < 0.04, "idle green: {} vs its start {}", r.green.approach, s[1]);
        assert!(r.red.approach <= s[0] + 0.04, "red {} beyond its start {}", r.red.approach, s[0]);
        if r.red.result == TeamResult::Win {
            wins += 1;
            assert!(r.red.approach < 1.0 + 0.04, "a capture within 1.0, approach {}", r.red.approach);
        } else {
            assert!(r.red.approach > 1.0 - 0.04);
        }
    }
    assert!(wins >= 30, "kb captures in the arena: {wins} of 40");
}

/// docs/NUMERICS.md: the tests run with the step's arithmetic checked (the `overflow-checks` feature, which the
/// crate's dev-dependency on itself turns on), so an intermediate that leaves i32 fails a test
/// instead of wrapping silently; the release build users run has no checks.
#[test]
fn the_step_arithmetic_is_checked_in_tests() {
    use ctf_evo::fixed::ck;
    const { assert!(ck::CHECKED, "test builds must have the overflow-checks feature") };
    assert_eq!(ck::mul(-46340, 46340), -2_147_395_600);
    for overflow in [
        std::panic::catch_unwind(|| ck::mul(1 << 16, 1 << 15)),
        std::panic::catch_unwind(|| ck::add(i32::MAX, 1)),
        std::panic::catch_unwind(|| ck::sub(i32::MIN, 1)),
        std::panic::catch_unwind(|| ck::shl(1 << 17, 14)),
    ] {
        assert!(overflow.is_err());
    }
    assert_eq!(ck::shl(-(1 << 16), 14), -(1 << 30));
}
