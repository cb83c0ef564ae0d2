//! What controllers do in a tournament's games, measured by replaying them on the CPU step by step
//! (outside the hashed game state: no game's result or `state_hash` changes): how often a team reaches
//! the goal and when, how long and straight its robots' paths are, how much time they spend near their
//! own goal (defence), how often they touch an opponent (blocking), and how far apart they keep.

use crate::config::ValidConfig;
use crate::fixed::POS_ONE;
use crate::game::{Batch, GameSpec};
use crate::result::Winner;
use crate::step;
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
    let (sh, mut parts) = step::split_games(&mut batch, None);
    let per_game: Vec<[Acc; 2]> = parts
        .par_iter_mut()
        .map(|(g, r, a)| {
            let mut acc = [Acc::default(), Acc::default()];
            let starts: Vec<(f64, f64)> = r.iter().map(|x| (x.x as f64, x.y as f64)).collect();
            let mut prev = starts.clone();
            let mut path = vec![0.0; r.len()];
            while g.running() {
                step::step_game(&sh, g, r, a, None);
                for (i, x) in r.iter().enumerate() {
                    let t = i / k;
                    let (px, py) = (x.x as f64, x.y as f64);
                    path[i] += ((px - prev[i].0).powi(2) + (py - prev[i].1).powi(2)).sqrt() / unit;
                    prev[i] = (px, py);
                    let d_goal = ((px - g.goal_x[t] as f64).powi(2) + (py - g.goal_y[t] as f64).powi(2)).sqrt() / unit;
                    acc[t].near += (d_goal < NEAR_GOAL) as u32 as f64;
                    acc[t].robot_steps += 1.0;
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
                }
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
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
