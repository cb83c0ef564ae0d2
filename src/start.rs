//! Seeded starts: where a game's goals and robots begin ([`make_start`]), and a game begun again at a
//! new start ([`restart_game`], the Python environment's resets).

use crate::fixed::{self, to_geo};
use crate::game::{circle_hits_wall, closer_than, d2_q6, pack_world, Game, Robot, RUNNING};
use crate::rng::Rng;
use crate::world::World;
use anyhow::{bail, Result};

/// Goal and robot poses at the start of a game (Q16 positions, binary-angle headings).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Start {
    pub goals: [(i32, i32); 2],
    /// Red robots first, then green.
    pub robots: Vec<(i32, i32, i32)>,
}

/// A seeded start (docs/DESIGN.md, "The game"): goals at least D apart, robots clear of walls, goals and each other, and not
/// within the clearance of a goal; headings uniform. An impossible world is an error, not a hang.
pub fn make_start(world: &World, cfg: &crate::config::GameConfig, seed: u64) -> Result<Start> {
    let mut rng = Rng::new(seed, 0x0057_4741_5254);
    let mut cells = Vec::new();
    let wh = pack_world(world, &mut cells);
    let (w16, h16) = (world.width as u64 * fixed::POS_ONE as u64, world.height as u64 * fixed::POS_ONE as u64);
    const TRIES: usize = 20_000;
    let clearance = 0.05;
    let place = |rng: &mut Rng, radius: f64, ok: &dyn Fn(i32, i32) -> bool, what: &str| -> Result<(i32, i32)> {
        let rq = to_geo(radius + clearance);
        for _ in 0..TRIES {
            let x = rng.below(w16) as i32;
            let y = rng.below(h16) as i32;
            if !circle_hits_wall(&cells, &wh, x >> 6, y >> 6, rq) && ok(x, y) {
                return Ok((x, y));
            }
        }
        bail!(
            "world {}: cannot place {what} after {TRIES} tries (too little free space for this team size?)",
            world.name
        )
    };
    let d = to_geo(world.min_competence_distance());
    let g0 = place(&mut rng, cfg.goal_radius, &|_, _| true, "the red goal")?;
    let g1 = place(
        &mut rng,
        cfg.goal_radius,
        // in i64: D is half the world's side, up to 128 units, whose square overflows i32 in Q10
        &|x, y| {
            let (dx, dy) = (((x >> 6) - (g0.0 >> 6)) as i64, ((y >> 6) - (g0.1 >> 6)) as i64);
            dx * dx + dy * dy >= d as i64 * d as i64
        },
        "the green goal at distance D from the red one",
    )?;
    let goal_clear = to_geo(cfg.start_goal_clearance.max(cfg.robot_radius + cfg.goal_radius + clearance));
    let robot_clear = to_geo(2.0 * cfg.robot_radius + clearance);
    let mut robots: Vec<(i32, i32, i32)> = Vec::new();
    for i in 0..2 * cfg.team_size as usize {
        let placed = robots.clone();
        let (x, y) = place(
            &mut rng,
            cfg.robot_radius,
            &|x, y| {
                let (gx, gy) = (x >> 6, y >> 6);
                !closer_than(gx, gy, g0.0 >> 6, g0.1 >> 6, goal_clear)
                    && !closer_than(gx, gy, g1.0 >> 6, g1.1 >> 6, goal_clear)
                    && placed.iter().all(|&(rx, ry, _)| !closer_than(gx, gy, rx >> 6, ry >> 6, robot_clear))
            },
            &format!("robot {i}"),
        )?;
        let heading = rng.below(fixed::ANGLE_ONE_TURN as u64) as i32;
        robots.push((x, y, heading));
    }
    Ok(Start { goals: [g0, g1], robots })
}

/// A game begun again at `start`: step 0, no outcome, no saturation, its robots' records begun there and
/// its networks' neuron values (`acts`) zeroed; its world and controllers stay.
pub fn restart_game(game: &mut Game, robots: &mut [Robot], acts: &mut [i32], start: &Start) {
    acts.fill(0);
    *game = Game { step: 0, outcome: RUNNING, capture_step: 0, saturated: [0; 2], ..*game };
    set_start(game, robots, start);
}

/// Put a game's goals and robots (red then green) at `start`, with their records begun there.
pub(crate) fn set_start(game: &mut Game, robots: &mut [Robot], start: &Start) {
    let k = robots.len() / 2;
    game.goal_x = [start.goals[0].0, start.goals[1].0];
    game.goal_y = [start.goals[0].1, start.goals[1].1];
    for (j, (rb, &(x, y, h))) in robots.iter_mut().zip(&start.robots).enumerate() {
        let (gx, gy) = start.goals[1 - j / k];
        *rb = Robot {
            x,
            y,
            heading: h,
            start_x: x,
            start_y: y,
            anchor_x: x,
            anchor_y: y,
            max_d2: 0,
            stuck: 0,
            goal_d2: d2_q6(x, y, gx, gy),
        };
    }
}
