//! What controllers do in a tournament's games, measured by replaying them on the CPU step by step
//! (outside the hashed game state: no game's result or `state_hash` changes): how often a team reaches
//! the goal and when, how long and straight its robots' paths are, how much time they spend near their
//! own goal (defence), how often they touch an opponent (blocking), and how far apart they keep; and
//! the same per robot, so that roles show: in each game a team's robots are ranked by the time they
//! spend near their own goal (rank 0 the most defensive), and each rank's figures are summed over games.

use crate::config::ValidConfig;
use crate::fixed::POS_ONE;
use crate::game::{Batch, GameSpec};
use crate::result::Winner;
use crate::sense::{OPPONENT_GOAL, SECTORS};
use crate::step::{self, RobotTrace};
use crate::world::World;
use anyhow::Result;
use rayon::prelude::*;
use serde::Serialize;

/// A robot within this distance of its own goal's centre is defending it (units).
pub const NEAR_GOAL: f64 = 3.0;
/// Two robots of opposite teams whose centres are within `2 · robot_radius + CONTACT_GAP` touch.
pub const CONTACT_GAP: f64 = 0.1;

/// One team's behaviour over a set of games (means over games, robots and steps as named).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Behaviour {
    pub games: u32,
    /// Share of games in which the team captured the opponent goal.
    pub capture_share: f64,
    /// The capture steps of those games: minimum, quartiles, maximum (empty when none).
    pub capture_steps: Vec<u32>,
    /// Mean path length of a robot per game, in units.
    pub path_length: f64,
    /// Mean over robots of (distance from start to end) / path length, in [0, 1] (robots that did not
    /// move count as 0).
    pub straightness: f64,
    /// Share of robot-steps spent within [`NEAR_GOAL`] of the team's own goal.
    pub near_own_goal: f64,
    /// Steps per game in which some robot of the team touches an opponent robot.
    pub contact_steps: f64,
    /// Mean distance between two robots of the team, over steps (units; 0 for a team of one).
    pub spread: f64,
    /// Per robot, by rank: in each game the team's robots are ordered by their steps near their own
    /// goal, most first (ties: fewer steps in the opponent's half first, then the robot's number).
    pub robots: Vec<RobotBehaviour>,
}

/// What the robot of one rank in its team does, over a set of games.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotBehaviour {
    /// Share of its steps within [`NEAR_GOAL`] of its own goal's centre.
    pub near_own_goal: f64,
    /// Share of its steps nearer the opponent goal's centre than its own goal's.
    pub opponent_half: f64,
    /// Share of its steps in windows of `game.stuck_window` steps in which it moved less than
    /// `game.stuck_distance` (the game's own stuck rule, counted in every window rather than once).
    pub stuck: f64,
    /// Mean path length per game, in units.
    pub path_length: f64,
    /// Share of games in which some reading of it saw the opponent goal.
    pub sighted_goal: f64,
    /// Mean step of its first sight of the opponent goal, over the games in which it saw it (0 if none).
    pub first_sight: f64,
}

/// One robot's sums (one game, or the games of a group for one rank).
#[derive(Default, Clone, Copy)]
struct RobotAcc {
    steps: f64,
    near: f64,
    opp_half: f64,
    stuck: f64,
    path: f64,
    games: f64,
    sighted: f64,
    first_sight: f64,
}

impl RobotAcc {
    fn add(&mut self, o: &RobotAcc) {
        self.steps += o.steps;
        self.near += o.near;
        self.opp_half += o.opp_half;
        self.stuck += o.stuck;
        self.path += o.path;
        self.games += o.games;
        self.sighted += o.sighted;
        self.first_sight += o.first_sight;
    }

    fn finish(&self) -> RobotBehaviour {
        let steps = self.steps.max(1.0);
        RobotBehaviour {
            near_own_goal: self.near / steps,
            opponent_half: self.opp_half / steps,
            stuck: self.stuck / steps,
            path_length: self.path / self.games.max(1.0),
            sighted_goal: self.sighted / self.games.max(1.0),
            first_sight: if self.sighted > 0.0 { self.first_sight / self.sighted } else { 0.0 },
        }
    }
}

/// A team's robots' sums of one game, ordered by rank (see [`Behaviour::robots`]).
fn ranked(robots: &[RobotAcc]) -> Vec<RobotAcc> {
    let mut order: Vec<usize> = (0..robots.len()).collect();
    order.sort_by(|&a, &b| {
        let (ra, rb) = (&robots[a], &robots[b]);
        rb.near.total_cmp(&ra.near).then(ra.opp_half.total_cmp(&rb.opp_half)).then(a.cmp(&b))
    });
    order.into_iter().map(|i| robots[i]).collect()
}

/// One team's sums over one game ([`Acc::capture`]) or over a group of games ([`Acc::captures`]).
#[derive(Default, Clone)]
struct Acc {
    games: u32,
    /// The step of this game's capture by the team, if it captured.
    capture: Option<u32>,
    /// How many of the group's games the team captured at each step (index: the step).
    captures: Vec<u64>,
    path: f64,
    straight: f64,
    near: f64,
    robot_steps: f64,
    contact: f64,
    spread: f64,
    spread_n: f64,
    /// Per rank.
    robots: Vec<RobotAcc>,
}

/// Replay every game and measure team `team_of[g]` (0 red, 1 green) of game g, and its opponent.
/// Returns per group (the measured team's, its opponent's) behaviour over the games of that group:
/// `group[g]` says which of `groups` results game g adds to.
pub fn measure(
    cfg: &ValidConfig,
    worlds: &[World],
    specs: &[GameSpec],
    team_of: &[usize],
    group: &[usize],
    groups: usize,
) -> Result<Vec<(Behaviour, Behaviour)>> {
    let mut m = Measures::new(groups);
    m.add(cfg, worlds, specs, team_of, group)?;
    Ok(m.finish())
}

/// [`measure`] over games given a batch at a time: the sums are taken in the games' order, so the
/// result does not depend on how the games were split into batches.
pub struct Measures {
    sums: Vec<(Acc, Acc)>,
}

impl Measures {
    pub fn new(groups: usize) -> Measures {
        Measures { sums: vec![(Acc::default(), Acc::default()); groups] }
    }

    /// Replay `specs` and add each to its group, as [`measure`] does.
    pub fn add(
        &mut self,
        cfg: &ValidConfig,
        worlds: &[World],
        specs: &[GameSpec],
        team_of: &[usize],
        group: &[usize],
    ) -> Result<()> {
        let per_game = play_and_measure(cfg, worlds, specs)?;
        for ((acc, &t), &gi) in per_game.iter().zip(team_of).zip(group) {
            add(&mut self.sums[gi].0, &acc[t]);
            add(&mut self.sums[gi].1, &acc[1 - t]);
        }
        Ok(())
    }

    pub fn finish(self) -> Vec<(Behaviour, Behaviour)> {
        self.sums.into_iter().map(|(a, b)| (finish(a), finish(b))).collect()
    }
}

/// Both teams' sums of each game of `specs`.
fn play_and_measure(cfg: &ValidConfig, worlds: &[World], specs: &[GameSpec]) -> Result<Vec<[Acc; 2]>> {
    let mut batch = Batch::new(cfg, worlds, specs)?;
    let k = cfg.game.team_size as usize;
    let unit = POS_ONE as f64;
    let touch = (2.0 * cfg.game.robot_radius + CONTACT_GAP) * unit;
    let (window, stuck_d2) = (cfg.game.stuck_window, batch.params.stuck_d2);
    let (sh, mut parts) = step::split_games(&mut batch, None);
    let per_game: Vec<[Acc; 2]> = parts
        .par_iter_mut()
        .map(|(g, r, a)| {
            let mut acc = [Acc::default(), Acc::default()];
            let starts: Vec<(f64, f64)> = r.iter().map(|x| (x.x as f64, x.y as f64)).collect();
            let mut prev = starts.clone();
            // where each robot's current stuck window began (Q16, as the game keeps it)
            let mut anchor: Vec<(i32, i32)> = r.iter().map(|x| (x.x, x.y)).collect();
            let mut path = vec![0.0; r.len()];
            let mut robot = vec![RobotAcc { games: 1.0, ..RobotAcc::default() }; r.len()];
            let mut trace: Vec<RobotTrace> = Vec::with_capacity(r.len());
            let goal_sectors = OPPONENT_GOAL * SECTORS..(OPPONENT_GOAL + 1) * SECTORS;
            while g.running() {
                trace.clear();
                step::step_game(&sh, g, r, a, Some(&mut trace));
                let window_end = g.step.is_multiple_of(window);
                for (i, x) in r.iter().enumerate() {
                    let t = i / k;
                    let (px, py) = (x.x as f64, x.y as f64);
                    path[i] += ((px - prev[i].0).powi(2) + (py - prev[i].1).powi(2)).sqrt() / unit;
                    prev[i] = (px, py);
                    let dist = |gx: i32, gy: i32| ((px - gx as f64).powi(2) + (py - gy as f64).powi(2)).sqrt() / unit;
                    let d_goal = dist(g.goal_x[t], g.goal_y[t]);
                    let d_opp = dist(g.goal_x[1 - t], g.goal_y[1 - t]);
                    let ra = &mut robot[i];
                    ra.steps += 1.0;
                    ra.near += (d_goal < NEAR_GOAL) as u32 as f64;
                    ra.opp_half += (d_opp < d_goal) as u32 as f64;
                    if window_end {
                        // the game's own test (game::resolve_step), in its integers
                        if crate::game::d2_q6(x.x, x.y, anchor[i].0, anchor[i].1) < stuck_d2 {
                            ra.stuck += window as f64;
                        }
                        anchor[i] = (x.x, x.y);
                    }
                    if ra.sighted == 0.0 && trace[i].readings[goal_sectors.clone()].iter().any(|&v| v > 0) {
                        ra.sighted = 1.0;
                        ra.first_sight = g.step as f64;
                    }
                }
                for t in 0..2 {
                    let mine = &r[t * k..(t + 1) * k];
                    let theirs = &r[(1 - t) * k..(2 - t) * k];
                    let touching = mine.iter().any(|m| {
                        theirs.iter().any(|o| {
                            ((m.x as f64 - o.x as f64).powi(2) + (m.y as f64 - o.y as f64).powi(2)).sqrt() < touch
                        })
                    });
                    acc[t].contact += touching as u32 as f64;
                    for i in 0..k {
                        for j in i + 1..k {
                            acc[t].spread += ((mine[i].x as f64 - mine[j].x as f64).powi(2)
                                + (mine[i].y as f64 - mine[j].y as f64).powi(2))
                            .sqrt()
                                / unit;
                            acc[t].spread_n += 1.0;
                        }
                    }
                }
            }
            for (t, a) in acc.iter_mut().enumerate() {
                a.games = 1;
                if g.winner() == Some(Winner::team(t)) {
                    a.capture = Some(g.capture_step);
                }
                for i in t * k..(t + 1) * k {
                    a.path += path[i] / k as f64;
                    let net = ((prev[i].0 - starts[i].0).powi(2) + (prev[i].1 - starts[i].1).powi(2)).sqrt() / unit;
                    a.straight += if path[i] > 1e-9 { net / path[i] } else { 0.0 } / k as f64;
                    robot[i].path = path[i];
                    a.near += robot[i].near;
                    a.robot_steps += robot[i].steps;
                }
                a.robots = ranked(&robot[t * k..(t + 1) * k]);
            }
            acc
        })
        .collect();
    Ok(per_game)
}

fn add(s: &mut Acc, a: &Acc) {
    s.games += a.games;
    if let Some(step) = a.capture {
        let step = step as usize;
        if s.captures.len() <= step {
            s.captures.resize(step + 1, 0);
        }
        s.captures[step] += 1;
    }
    s.path += a.path;
    s.straight += a.straight;
    s.near += a.near;
    s.robot_steps += a.robot_steps;
    s.contact += a.contact;
    s.spread += a.spread;
    s.spread_n += a.spread_n;
    if s.robots.len() < a.robots.len() {
        s.robots.resize(a.robots.len(), RobotAcc::default());
    }
    for (sum, r) in s.robots.iter_mut().zip(&a.robots) {
        sum.add(r);
    }
}

fn finish(a: Acc) -> Behaviour {
    let n = a.games.max(1) as f64;
    let captured: u64 = a.captures.iter().sum();
    // the k-th smallest capture step (from 0), read off the counts
    let kth = |k: u64| {
        let mut seen = 0;
        a.captures.iter().position(|&c| {
            seen += c;
            seen > k
        })
    };
    let q = |f: f64| kth(((captured - 1) as f64 * f).round() as u64).map_or(0, |s| s as u32);
    let capture_steps = if captured == 0 { Vec::new() } else { vec![q(0.0), q(0.25), q(0.5), q(0.75), q(1.0)] };
    Behaviour {
        games: a.games,
        capture_share: captured as f64 / n,
        capture_steps,
        path_length: a.path / n,
        straightness: a.straight / n,
        near_own_goal: a.near / a.robot_steps.max(1.0),
        contact_steps: a.contact / n,
        spread: a.spread / a.spread_n.max(1.0),
        robots: a.robots.iter().map(RobotAcc::finish).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn robots_rank_by_steps_near_their_own_goal_then_fewer_in_the_opponents_half() {
        let r = |near: f64, opp_half: f64, path: f64| RobotAcc { near, opp_half, path, ..RobotAcc::default() };
        let order = ranked(&[r(5.0, 1.0, 1.0), r(9.0, 0.0, 2.0), r(5.0, 0.0, 3.0), r(5.0, 0.0, 4.0)]);
        let paths: Vec<f64> = order.iter().map(|a| a.path).collect();
        assert_eq!(paths, [2.0, 3.0, 4.0, 1.0]);
    }

    #[test]
    fn capture_quantiles_are_the_sorted_steps_read_off_the_counts() {
        let mut sum = Acc::default();
        for step in [9, 3, 5, 3, 120] {
            add(&mut sum, &Acc { games: 1, capture: Some(step), ..Acc::default() });
        }
        add(&mut sum, &Acc { games: 1, ..Acc::default() });
        let b = finish(sum);
        // sorted 3 3 5 9 120: positions 0, 1, 2, 3, 4
        assert_eq!(b.capture_steps, [3, 3, 5, 9, 120]);
        assert_eq!((b.games, b.capture_share), (6, 5.0 / 6.0));
        let mut two = Acc::default();
        for step in [40, 10] {
            add(&mut two, &Acc { games: 1, capture: Some(step), ..Acc::default() });
        }
        // positions 0, round(0.25) = 0, round(0.5) = 1 (ties away from zero), 1, 1
        assert_eq!(finish(two).capture_steps, [10, 10, 40, 40, 40]);
        assert!(finish(Acc { games: 3, ..Acc::default() }).capture_steps.is_empty());
    }
}
