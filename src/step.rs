//! The reference step, the CPU twin of `shaders/step.wgsl`: [`think`] per robot (sense, controller,
//! proposed move) from the state before the step, then [`resolve`] per game (saturation marks, moves and
//! rules). It calls the same kernels (`sense`, `net::eval`, `control::kb`, `game::propose`,
//! `game::resolve_step`) that the shaders mirror. The CPU backend, the replay recorder, the behaviour
//! statistics and the Python environment all step games through this module.

use crate::fixed::{tables, VAL_ONE};
use crate::game::{self, Batch, Game, Robot, StepParams, WorldHeader, CTRL_IDLE, CTRL_KB, CTRL_NET, CTRL_ORACLE};
use crate::lanes::vector::{I32s, Portable};
use crate::lanes::{self, LaneTables};
use crate::layout::MAX_ROBOTS;
use crate::net::{self, PackedNets, NET_VALUES, N_INPUTS, N_READINGS};
use crate::sense;

/// The read-only part of a batch that every game step needs.
pub struct Shared<'a> {
    pub params: &'a StepParams,
    pub worlds: &'a [WorldHeader],
    pub cells: &'a [u32],
    pub nets: &'a PackedNets,
    pub fields: &'a crate::oracle::Fields,
    pub ray_offsets: &'a [i32],
    /// What the lane kernels read besides the batch; `None` where only the reference kernels run.
    pub lanes: Option<&'a LaneTables>,
}

/// What one step computed for one robot (for per-step parity tests and debugging).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RobotTrace {
    pub readings: Vec<i32>,
    pub motors: (i32, i32),
}

/// Advance one game by one step, as the shaders do (shaders/step.wgsl): [`think`] for every robot, from
/// the state before the step, then [`resolve`]. `acts` is this game's slice of the activation array. If
/// `trace` is given, each robot's readings and motor commands are appended to it.
pub fn step_game(
    sh: &Shared,
    game: &mut Game,
    robots: &mut [Robot],
    acts: &mut [i32],
    trace: Option<&mut Vec<RobotTrace>>,
) {
    step_game_lanes::<Portable<1>>(sh, game, robots, acts, trace)
}

/// [`step_game`] with the sensing in lanes of `V` (one lane: the reference kernels); the same result
/// for every lane type ([`crate::lanes`]).
#[inline(always)]
pub fn step_game_lanes<V: I32s>(
    sh: &Shared,
    game: &mut Game,
    robots: &mut [Robot],
    acts: &mut [i32],
    mut trace: Option<&mut Vec<RobotTrace>>,
) {
    let mut proposals = [(0i32, 0i32, 0i32); MAX_ROBOTS as usize];
    let mut saturated = [false; MAX_ROBOTS as usize];
    let mut vals = [0i32; NET_VALUES];
    for i in 0..robots.len() {
        let (p, sat) = think::<V>(sh, game, robots, i, acts, &mut vals, trace.as_deref_mut());
        proposals[i] = p;
        saturated[i] = sat;
    }
    resolve(sh, game, robots, &proposals[..robots.len()], &saturated[..robots.len()]);
}

/// Mirrors `think` in shaders/step.wgsl: robot `i` senses, its controller computes its wheel commands
/// (a network reads and writes its slice of `acts`: red's robots first, then green's), and it proposes
/// a move. Returns the proposal and whether the network saturated. `vals` is scratch space, passed in
/// so that a step does not clear 1.6 KB per robot.
// inlined into `step_game`: as a call it cost 3.5 % of the CPU backend's speed (docs/bench-pinned.sh)
#[inline(always)]
pub fn think<V: I32s>(
    sh: &Shared,
    game: &Game,
    robots: &[Robot],
    i: usize,
    acts: &mut [i32],
    vals: &mut [i32; NET_VALUES],
    trace: Option<&mut Vec<RobotTrace>>,
) -> ((i32, i32, i32), bool) {
    let p = sh.params;
    let k = p.team_size as usize;
    let team = i / k;
    let ctrl = game.controller[team];
    let mut sat = false;
    let (left, right) = if ctrl == CTRL_IDLE {
        if let Some(t) = trace {
            t.push(RobotTrace { readings: vec![0; N_READINGS], motors: (0, 0) });
        }
        (0, 0)
    } else {
        let world = &sh.worlds[game.world as usize];
        match sh.lanes {
            Some(t) if V::N > 1 => lanes::sense::sense::<V>(p, t, game, robots, i, &mut vals[..N_READINGS]),
            _ => sense::sense(p, world, sh.cells, game, robots, i, sh.ray_offsets, &mut vals[..N_READINGS]),
        }
        vals[net::BIAS] = VAL_ONE;
        let m = if ctrl == CTRL_KB {
            crate::control::kb(&vals[..N_READINGS])
        } else if ctrl >= CTRL_ORACLE {
            crate::oracle::steer(p, sh.fields.field(ctrl - CTRL_ORACLE), game, robots, i)
        } else {
            let idx = ctrl - CTRL_NET;
            let s = sh.nets.state_size(idx);
            let mut at = (i % k) * s;
            let red = game.controller[0];
            if team == 1 && game::is_net(red) {
                at += k * sh.nets.state_size(red - CTRL_NET);
            }
            let state = &mut acts[at..at + s];
            vals[N_INPUTS..N_INPUTS + s].copy_from_slice(state);
            vals[N_INPUTS + s] = net::ROLE_VALUES[k][i % k];
            let (l, r, s_) = if V::N > 1 && sh.lanes.is_some() {
                lanes::net::eval::<V>(sh.nets, idx, vals, &tables().squash)
            } else {
                net::eval(sh.nets, idx, vals, &tables().squash)
            };
            state.copy_from_slice(&vals[N_INPUTS..N_INPUTS + s]);
            sat = s_;
            (l, r)
        };
        if let Some(t) = trace {
            t.push(RobotTrace { readings: vals[..N_READINGS].to_vec(), motors: m });
        }
        m
    };
    (game::propose(p, &robots[i], left, right), sat)
}

/// Mirrors `resolve` in shaders/step.wgsl: a team whose network saturated this step is marked, then the
/// moves and the rules apply ([`game::resolve_step`]).
#[inline(always)]
pub fn resolve(sh: &Shared, game: &mut Game, robots: &mut [Robot], proposals: &[(i32, i32, i32)], saturated: &[bool]) {
    let k = sh.params.team_size as usize;
    for (i, &s) in saturated.iter().enumerate() {
        game.saturated[i / k] |= s as u32;
    }
    game::resolve_step(sh.params, &sh.worlds[game.world as usize], sh.cells, game, robots, proposals);
}

/// One game's mutable part of a batch: its header, robots and activations.
pub type GamePart<'a> = (&'a mut Game, &'a mut [Robot], &'a mut [i32]);

/// Split a batch into per-game mutable parts: (header, robots, activations); `lanes` as in
/// [`Shared::lanes`].
pub fn split_games<'a>(b: &'a mut Batch, lanes: Option<&'a LaneTables>) -> (Shared<'a>, Vec<GamePart<'a>>) {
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
    let sh = Shared {
        params: &b.params,
        worlds: &b.worlds,
        cells: &b.cells,
        nets: &b.nets,
        fields: &b.fields,
        ray_offsets: &b.ray_offsets,
        lanes,
    };
    (sh, parts)
}
