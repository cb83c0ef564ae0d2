//! The CPU reference backend: each game is stepped to its end by one thread, games in parallel with
//! rayon. The per-robot work calls the same kernels (`sense`, `net::eval`, `control::kb`,
//! `game::propose`, `game::resolve_step`) that the shaders mirror.

use super::Backend;
use crate::fixed::{tables, VAL_ONE};
use crate::game::{self, Batch, Game, Robot, StepParams, WorldHeader, CTRL_IDLE, CTRL_KB, CTRL_NET, RUNNING};
use crate::net::{self, PackedNets, N_INPUTS, N_READINGS};
use crate::sense;
use anyhow::Result;
use rayon::prelude::*;

/// The read-only part of a batch that every game step needs.
pub struct Shared<'a> {
    pub params: &'a StepParams,
    pub worlds: &'a [WorldHeader],
    pub cells: &'a [u32],
    pub nets: &'a PackedNets,
    pub ray_offsets: &'a [i32],
}

impl<'a> Shared<'a> {
    pub fn of(b: &'a Batch) -> Shared<'a> {
        Shared { params: &b.params, worlds: &b.worlds, cells: &b.cells, nets: &b.nets, ray_offsets: &b.ray_offsets }
    }
}

/// What one step computed for one robot (for per-step parity tests and debugging).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RobotTrace {
    pub readings: Vec<i32>,
    pub motors: (i32, i32),
}

/// Advance one game by one step. `acts` is this game's slice of the activation array. If `trace` is
/// given, each robot's readings and motor commands are appended to it.
pub fn step_game(
    sh: &Shared,
    game: &mut Game,
    robots: &mut [Robot],
    acts: &mut [i32],
    mut trace: Option<&mut Vec<RobotTrace>>,
) {
    let p = sh.params;
    let k = p.team_size as usize;
    let world = &sh.worlds[game.world as usize];
    let squash = &tables().squash;
    let mut vals = [0i32; N_INPUTS + net::MAX_HIDDEN + net::N_OUTPUTS];
    let mut proposals = [(0i32, 0i32, 0i32); 16];
    let mut act_at = 0usize;
    for i in 0..robots.len() {
        let team = i / k;
        let ctrl = game.controller[team];
        let (left, right) = if ctrl == CTRL_IDLE {
            if let Some(t) = trace.as_deref_mut() {
                t.push(RobotTrace { readings: vec![0; N_READINGS], motors: (0, 0) });
            }
            (0, 0)
        } else {
            sense::sense(p, world, sh.cells, game, robots, i, sh.ray_offsets, &mut vals[..N_READINGS]);
            vals[net::BIAS] = VAL_ONE;
            let m = if ctrl == CTRL_KB {
                crate::control::kb(&vals[..N_READINGS])
            } else {
                let idx = ctrl - CTRL_NET;
                let s = sh.nets.state_size(idx);
                let state = &mut acts[act_at..act_at + s];
                act_at += s;
                vals[N_INPUTS..N_INPUTS + s].copy_from_slice(state);
                let (l, r, sat) = net::eval(sh.nets, idx, &mut vals, squash);
                state.copy_from_slice(&vals[N_INPUTS..N_INPUTS + s]);
                game.saturated[team] |= sat as u32;
                (l, r)
            };
            if let Some(t) = trace.as_deref_mut() {
                t.push(RobotTrace { readings: vals[..N_READINGS].to_vec(), motors: m });
            }
            m
        };
        proposals[i] = game::propose(p, &robots[i], left, right);
    }
    game::resolve_step(p, world, sh.cells, game, robots, &proposals[..robots.len()]);
}

/// One game's mutable part of a batch: its header, robots and activations.
pub type GamePart<'a> = (&'a mut Game, &'a mut [Robot], &'a mut [i32]);

/// Split a batch into per-game mutable parts: (header, robots, activations).
pub fn split_games(b: &mut Batch) -> (Shared<'_>, Vec<GamePart<'_>>) {
    let per = b.robots_per_game();
    let n = b.games.len();
    let mut ends: Vec<usize> = b.games.iter().skip(1).map(|g| g.act_offset as usize).collect();
    ends.push(b.activations.len());
    let mut parts = Vec::with_capacity(n);
    let mut acts: &mut [i32] = &mut b.activations;
    let mut taken = 0usize;
    for ((g, r), end) in b.games.iter_mut().zip(b.robots.chunks_mut(per)).zip(ends) {
        let (head, tail) = std::mem::take(&mut acts).split_at_mut(end - taken);
        taken = end;
        acts = tail;
        parts.push((g, r, head));
    }
    let sh =
        Shared { params: &b.params, worlds: &b.worlds, cells: &b.cells, nets: &b.nets, ray_offsets: &b.ray_offsets };
    (sh, parts)
}

/// The reference backend. `threads: None` uses rayon's global pool (all cores).
pub struct CpuBackend {
    pool: Option<rayon::ThreadPool>,
}

impl CpuBackend {
    pub fn new(threads: Option<usize>) -> Result<CpuBackend> {
        let pool = match threads {
            Some(0) => anyhow::bail!("--threads must be at least 1"),
            Some(n) => Some(rayon::ThreadPoolBuilder::new().num_threads(n).build()?),
            None => None,
        };
        Ok(CpuBackend { pool })
    }

    fn threads(&self) -> usize {
        self.pool.as_ref().map_or_else(rayon::current_num_threads, |p| p.current_num_threads())
    }
}

impl Backend for CpuBackend {
    fn name(&self) -> String {
        format!("cpu (rayon, {} threads)", self.threads())
    }

    fn play_steps(&self, batch: &mut Batch, steps: u32) -> Result<()> {
        let (sh, parts) = split_games(batch);
        let run = || {
            parts.into_par_iter().with_min_len(4).for_each(|(g, r, a)| {
                let mut left = steps;
                while g.outcome == RUNNING && left > 0 {
                    step_game(&sh, g, r, a, None);
                    left -= 1;
                }
            })
        };
        match &self.pool {
            Some(p) => p.install(run),
            None => run(),
        }
        Ok(())
    }
}
