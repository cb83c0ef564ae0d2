//! A batch of games as flat `#[repr(C)]` arrays (the layout the shaders bind), and the rules of one
//! step that are not sensing or thinking (shaders/game.wgsl mirrors them): motion, collision refusal,
//! capture, statistics. The starts are [`crate::start`]'s.
//!
//! Data flow: [`GameSpec`]s (world, start seed, two controllers) → [`Batch`] (flat arrays) → a backend
//! plays it → [`Outcome`]s → [`crate::result`].

use crate::fixed::{self, ck, tables, GEO_SHIFT, POS_SHIFT};
use crate::net::{Genome, PackedNets};
use crate::start::{make_start, restart_game, set_start, Start};
use crate::world::World;
use anyhow::{bail, Result};
use bytemuck::Zeroable;
use std::sync::Arc;

pub use crate::layout::{
    is_net, Game, Outcome, Robot, StepParams, WorldHeader, CTRL_IDLE, CTRL_KB, CTRL_NET, CTRL_ORACLE, DRAW, GREEN_WINS,
    MAX_ROBOTS, RED_WINS, RUNNING,
};
use crate::oracle::Fields;

/// Append a world's cells, with their wall border, to a packed cell array.
pub fn pack_world(w: &World, cells: &mut Vec<u32>) -> WorldHeader {
    let h = WorldHeader {
        width: w.width as u32,
        height: w.height as u32,
        cell_offset: cells.len() as u32,
        stride: w.width as u32 + 2,
    };
    cells.extend(std::iter::repeat_n(1, w.width + 2));
    for row in w.cells.chunks(w.width) {
        cells.push(1);
        cells.extend(row.iter().map(|&c| c as u32));
        cells.push(1);
    }
    cells.extend(std::iter::repeat_n(1, w.width + 2));
    h
}

/// What plays one side of a game.
#[derive(Debug, Clone)]
pub enum Controller {
    Idle,
    Kb,
    Net(Arc<Genome>),
    /// The map-aware ceiling (src/oracle.rs): never trained or selected.
    Oracle,
}

impl Controller {
    /// Neuron values a robot of this side keeps between steps (hidden neurons and outputs; 0 for kb
    /// and idle): what it adds to a batch's activations.
    pub fn state_size(&self) -> usize {
        match self {
            Controller::Net(g) => g.hidden + crate::net::N_OUTPUTS,
            _ => 0,
        }
    }

    /// [`Controller::bytes_per_game`] as neuron values a robot (what [`crate::memory`] counts in),
    /// rounded up.
    pub fn memory_state(&self, team_size: u32, world: &World) -> usize {
        self.bytes_per_game(team_size, world).div_ceil(4 * team_size as u128) as usize
    }

    pub fn is_oracle(&self) -> bool {
        matches!(self, Controller::Oracle)
    }

    /// Bytes this side may add to a game in `world` beyond its header and robots: its networks'
    /// neuron values, or the oracle's distance field (at most one a game and side; games that share a
    /// world and goal cell share it).
    pub fn bytes_per_game(&self, team_size: u32, world: &World) -> u128 {
        match self {
            Controller::Oracle => 4 * crate::oracle::field_words(world.width, world.height) as u128,
            _ => 4 * team_size as u128 * self.state_size() as u128,
        }
    }
}

/// One game to play: a world (index into the batch's worlds), the seed of its start, and the controllers.
#[derive(Debug, Clone)]
pub struct GameSpec {
    pub world: usize,
    pub start_seed: u64,
    pub red: Controller,
    pub green: Controller,
}

/// Does a circle (centre and radius Q10) overlap a wall cell or the border? The centre must lie within
/// half a unit of the world (always true of a robot and of a move it proposes), so that the cells
/// looked at lie in the packed border.
pub fn circle_hits_wall(cells: &[u32], w: &WorldHeader, cx: i32, cy: i32, r: i32) -> bool {
    let (x0, x1) = ((cx - r) >> GEO_SHIFT, (cx + r) >> GEO_SHIFT);
    let (y0, y1) = ((cy - r) >> GEO_SHIFT, (cy + r) >> GEO_SHIFT);
    for gy in y0..=y1 {
        for gx in x0..=x1 {
            if cells[w.index(gx, gy)] != 0 {
                // distance from the centre to the cell square; each component < r <= 512
                let dx = cx - cx.clamp(gx << GEO_SHIFT, (gx + 1) << GEO_SHIFT);
                let dy = cy - cy.clamp(gy << GEO_SHIFT, (gy + 1) << GEO_SHIFT);
                if ck::add(ck::mul(dx, dx), ck::mul(dy, dy)) < ck::mul(r, r) {
                    return true;
                }
            }
        }
    }
    false
}

/// Are two points (Q10) closer than `dist` (Q10, <= 4096)? Far points are rejected before squaring.
#[inline]
pub fn closer_than(ax: i32, ay: i32, bx: i32, by: i32, dist: i32) -> bool {
    let (dx, dy) = (ax - bx, ay - by);
    dx.abs() < dist && dy.abs() < dist && ck::add(ck::mul(dx, dx), ck::mul(dy, dy)) < ck::mul(dist, dist)
}

/// A batch of games in flat arrays, ready for any backend. The backend plays it in place.
#[derive(Debug, Clone)]
pub struct Batch {
    pub params: StepParams,
    pub worlds: Vec<WorldHeader>,
    /// All worlds' cells with their wall borders, 1 for a wall (see [`WorldHeader`]).
    pub cells: Vec<u32>,
    /// World names, for reports.
    pub world_names: Vec<String>,
    pub games: Vec<Game>,
    /// `2 · team_size` robots per game: red then green.
    pub robots: Vec<Robot>,
    pub nets: PackedNets,
    /// The oracle teams' distance fields (src/oracle.rs).
    pub fields: Fields,
    /// Persistent neuron values (hidden, then the two outputs) of every networked robot, Q12.
    pub activations: Vec<i32>,
    /// Ray direction offsets relative to the heading, binary angle, one per ray.
    pub ray_offsets: Vec<i32>,
}

impl Batch {
    /// Build a batch: seeded starts for every game, genomes packed into CSR arrays.
    pub fn new(cfg: &crate::config::ValidConfig, worlds: &[World], specs: &[GameSpec]) -> Result<Batch> {
        let params = cfg.step_params();
        // refused before anything is allocated, rather than aborting the process when it fails
        crate::memory::ensure_batch_fits(specs, worlds, params.team_size)?;
        let k = params.team_size as usize;
        let mut headers = Vec::new();
        let mut cells = Vec::new();
        for w in worlds {
            headers.push(pack_world(w, &mut cells));
        }
        let mut nets = PackedNets::default();
        let mut fields = Fields::default();
        let mut games = Vec::with_capacity(specs.len());
        let mut robots = Vec::with_capacity(specs.len() * 2 * k);
        let mut act_len = 0usize;
        // genomes shared between games are packed once
        let mut packed: std::collections::HashMap<*const Genome, u32> = Default::default();
        for (i, s) in specs.iter().enumerate() {
            let world =
                worlds.get(s.world).ok_or_else(|| anyhow::anyhow!("game {i}: world index {} out of range", s.world))?;
            let start = make_start(world, &cfg.game, s.start_seed)?;
            let mut code = |c: &Controller, team: usize| -> Result<u32> {
                Ok(match c {
                    Controller::Idle => CTRL_IDLE,
                    Controller::Kb => CTRL_KB,
                    // a team attacks the other team's goal
                    Controller::Oracle => {
                        let (w, goals) = (&headers[s.world], start.goals);
                        CTRL_ORACLE + fields.field_for(&params, s.world as u32, w, &cells, goals[1 - team], goals[team])
                    }
                    Controller::Net(g) => {
                        let key = Arc::as_ptr(g);
                        if let Some(&idx) = packed.get(&key) {
                            CTRL_NET + idx
                        } else {
                            g.validate(&cfg.net).map_err(|e| anyhow::anyhow!("game {i}: {e}"))?;
                            let idx = nets.push(g);
                            packed.insert(key, idx);
                            CTRL_NET + idx
                        }
                    }
                })
            };
            let controller = [code(&s.red, 0)?, code(&s.green, 1)?];
            let act_offset = act_len as u32;
            for c in controller {
                if is_net(c) {
                    act_len += k * nets.state_size(c - CTRL_NET);
                }
            }
            let mut game = Game {
                world: s.world as u32,
                step: 0,
                outcome: RUNNING,
                capture_step: 0,
                goal_x: [0; 2],
                goal_y: [0; 2],
                controller,
                saturated: [0; 2],
                act_offset,
                _pad: [0; 3],
            };
            let first = robots.len();
            robots.resize(first + 2 * k, Robot::zeroed());
            set_start(&mut game, &mut robots[first..], &start);
            games.push(game);
        }
        if act_len > u32::MAX as usize / 2 {
            bail!("batch too large: {act_len} activation values");
        }
        let ray_offsets = ray_offsets(params.n_rays);
        Ok(Batch {
            params,
            worlds: headers,
            cells,
            world_names: worlds.iter().map(|w| w.name.clone()).collect(),
            games,
            robots,
            nets,
            fields,
            activations: vec![0; act_len],
            ray_offsets,
        })
    }

    /// Point game `i`'s oracle sides at the fields of `start`'s goals, before the game begins again
    /// there (the Python environments restart games inside their parallel step, where the fields
    /// cannot grow).
    pub fn retarget_oracles(&mut self, i: usize, start: &Start) {
        let world = self.games[i].world;
        for team in 0..2 {
            if self.games[i].controller[team] >= CTRL_ORACLE {
                let w = &self.worlds[world as usize];
                let (p, goals) = (&self.params, start.goals);
                let f = self.fields.field_for(p, world, w, &self.cells, goals[1 - team], goals[team]);
                self.games[i].controller[team] = CTRL_ORACLE + f;
            }
        }
        // fields no game follows any more are dropped once they outnumber the games' (a Python
        // environment restarts its games for as long as it runs)
        if self.fields.len() > 2 * self.games.len() + 64 {
            self.fields = self.fields.for_games(&mut self.games);
        }
    }

    /// Start game `i` afresh at `start` (made for its world): see [`restart_game`]. An oracle side
    /// follows the field of its new target ([`Batch::retarget_oracles`]).
    pub fn restart(&mut self, i: usize, start: &Start) {
        self.retarget_oracles(i, start);
        let per = self.robots_per_game();
        let acts = self.games[i].act_offset as usize
            ..self.games.get(i + 1).map_or(self.activations.len(), |g| g.act_offset as usize);
        restart_game(&mut self.games[i], &mut self.robots[i * per..(i + 1) * per], &mut self.activations[acts], start);
    }

    pub fn robots_per_game(&self) -> usize {
        2 * self.params.team_size as usize
    }

    /// The outcome record of every game (mirrors shaders/step.wgsl `summarize`).
    pub fn outcomes(&self) -> Vec<Outcome> {
        let k = self.params.team_size as usize;
        self.games
            .iter()
            .zip(self.robots.chunks_exact(2 * k))
            .map(|(g, robots)| {
                let mut o =
                    Outcome { outcome: g.outcome, step: g.step, capture_step: g.capture_step, ..Outcome::zeroed() };
                for (t, rs) in robots.chunks_exact(k).enumerate() {
                    o.best_d2[t] = rs.iter().map(|r| r.max_d2).max().unwrap_or(0);
                    o.goal_d2[t] = rs.iter().map(|r| r.goal_d2).min().unwrap_or(0);
                    o.flags |=
                        ((g.saturated[t] != 0) as u32 * (1 << t)) | (rs.iter().any(|r| r.stuck != 0) as u32 * (4 << t));
                }
                o
            })
            .collect()
    }

    /// Results of every game (after a backend has played the batch).
    pub fn results(&self) -> Vec<crate::result::GameResult> {
        self.outcomes().iter().map(Outcome::result).collect()
    }

    /// FNV-1a over every game header, robot and activation: equal hashes mean equal final states.
    /// [`Robot::goal_d2`], a measurement added after the hash was pinned, is hashed as 0.
    pub fn state_hash(&self) -> u64 {
        let mut h = fixed::FNV_OFFSET;
        h = fixed::fnv1a(bytemuck::cast_slice(&self.games), h);
        let robots: Vec<Robot> = self.robots.iter().map(|r| Robot { goal_d2: 0, ..*r }).collect();
        h = fixed::fnv1a(bytemuck::cast_slice(&robots), h);
        fixed::fnv1a(bytemuck::cast_slice(&self.activations), h)
    }

    /// The games `range` of this batch as a batch of their own (worlds shared, genomes repacked), for a
    /// backend that must split a batch; [`Batch::merge`] writes its results back.
    pub fn sub_batch(&self, range: std::ops::Range<usize>) -> Batch {
        let per = self.robots_per_game();
        let mut nets = PackedNets::default();
        let mut remap: std::collections::HashMap<u32, u32> = Default::default();
        let act_start = self.games[range.start].act_offset as usize;
        let act_end = self.games.get(range.end).map_or(self.activations.len(), |g| g.act_offset as usize);
        let mut games: Vec<Game> = self.games[range.clone()]
            .iter()
            .map(|g| {
                let mut g = *g;
                for c in &mut g.controller {
                    if is_net(*c) {
                        *c = CTRL_NET
                            + *remap
                                .entry(*c - CTRL_NET)
                                .or_insert_with(|| nets.push_packed(&self.nets, *c - CTRL_NET));
                    }
                }
                g.act_offset -= act_start as u32;
                g
            })
            .collect();
        let fields = self.fields.for_games(&mut games);
        Batch {
            params: self.params,
            worlds: self.worlds.clone(),
            cells: self.cells.clone(),
            world_names: self.world_names.clone(),
            games,
            robots: self.robots[range.start * per..range.end * per].to_vec(),
            nets,
            fields,
            activations: self.activations[act_start..act_end].to_vec(),
            ray_offsets: self.ray_offsets.clone(),
        }
    }

    /// Write back what a backend did to [`Batch::sub_batch`]`(range)`.
    pub fn merge(&mut self, range: std::ops::Range<usize>, sub: &Batch) {
        let per = self.robots_per_game();
        let act_start = self.games[range.start].act_offset as usize;
        for (g, s) in self.games[range.clone()].iter_mut().zip(&sub.games) {
            (g.step, g.outcome, g.capture_step, g.saturated) = (s.step, s.outcome, s.capture_step, s.saturated);
        }
        self.robots[range.start * per..range.end * per].copy_from_slice(&sub.robots);
        self.activations[act_start..act_start + sub.activations.len()].copy_from_slice(&sub.activations);
    }

    /// Robot-steps played: steps × robots, summed over games.
    pub fn robot_steps(&self) -> u64 {
        self.games.iter().map(|g| g.step as u64).sum::<u64>() * self.robots_per_game() as u64
    }
}

/// The offsets (binary angle units) of `n` rays from the heading, evenly spread over 180°: ray i at
/// (i + 1/2)·180°/n − 90°, rounded down.
pub fn ray_offsets(n: u32) -> Vec<i32> {
    let n = n as i64;
    (0..n).map(|i| (((2 * i + 1) * 32768 / (2 * n)) - 16384) as i32).collect()
}

/// Motor commands (Q12, clamped to [-4096, 4096]) to a proposed pose: translate along the old heading,
/// then rotate. Bounds: |v| <= 16384 (speed <= 0.25), |v · cos| < 2^29; |vr - vl| · rot_mul < 2^31.
#[inline]
pub fn propose(p: &StepParams, r: &Robot, left: i32, right: i32) -> (i32, i32, i32) {
    let t = tables();
    let vl = ck::mul(left, p.wheel_speed) >> fixed::VAL_SHIFT;
    let vr = ck::mul(right, p.wheel_speed) >> fixed::VAL_SHIFT;
    let v = (vl + vr) >> 1;
    let k = fixed::trig_index(r.heading);
    let nx = ck::add(r.x, ck::mul(v, t.cos[k]) >> fixed::DIR_SHIFT);
    let ny = ck::add(r.y, ck::mul(v, t.sin[k]) >> fixed::DIR_SHIFT);
    let nh = (r.heading + (ck::mul(vr - vl, p.rot_mul) >> POS_SHIFT)) & fixed::ANGLE_MASK;
    (nx, ny, nh)
}

/// The squared distance between two Q16 points, each coordinate cut to Q6 first (the shaders do the
/// same): |d| < 2^14 for worlds up to 256 units, so the sum stays below 2^30.
#[inline]
pub(crate) fn d2_q6(ax: i32, ay: i32, bx: i32, by: i32) -> i32 {
    let (dx, dy) = ((ax >> 10) - (bx >> 10), (ay >> 10) - (by >> 10));
    ck::add(ck::mul(dx, dx), ck::mul(dy, dy))
}

/// Apply the proposed moves of one game's robots in parallel (docs/DESIGN.md, "The game"): a move is refused if the robot
/// would overlap a wall, a goal, or another robot at its old or its proposed place, so the result does
/// not depend on the order robots are processed in; rotation always applies. Then capture, stuck
/// windows, distance records and the step limit.
pub fn resolve_step(
    p: &StepParams,
    world: &WorldHeader,
    cells: &[u32],
    game: &mut Game,
    robots: &mut [Robot],
    proposals: &[(i32, i32, i32)],
) {
    let n = robots.len();
    let k = p.team_size as usize;
    let r = p.robot_radius;
    let two_r = 2 * r;
    let goal_clear = r + p.goal_radius;
    let mut accept = [false; MAX_ROBOTS as usize];
    for i in 0..n {
        let (nx, ny) = (proposals[i].0 >> 6, proposals[i].1 >> 6);
        let mut ok = !circle_hits_wall(cells, world, nx, ny, r);
        for g in 0..2 {
            ok &= !closer_than(nx, ny, game.goal_x[g] >> 6, game.goal_y[g] >> 6, goal_clear);
        }
        for j in 0..n {
            if j != i {
                ok &= !closer_than(nx, ny, robots[j].x >> 6, robots[j].y >> 6, two_r);
                ok &= !closer_than(nx, ny, proposals[j].0 >> 6, proposals[j].1 >> 6, two_r);
            }
        }
        accept[i] = ok;
    }
    let step = game.step + 1;
    let mut captured = [false; 2];
    for (i, rb) in robots.iter_mut().enumerate() {
        if accept[i] {
            rb.x = proposals[i].0;
            rb.y = proposals[i].1;
        }
        rb.heading = proposals[i].2;
        let team = i / k;
        let opp = 1 - team;
        captured[team] |=
            closer_than(rb.x >> 6, rb.y >> 6, game.goal_x[opp] >> 6, game.goal_y[opp] >> 6, p.capture_radius);
        rb.max_d2 = rb.max_d2.max(d2_q6(rb.x, rb.y, rb.start_x, rb.start_y));
        rb.goal_d2 = rb.goal_d2.min(d2_q6(rb.x, rb.y, game.goal_x[opp], game.goal_y[opp]));
        if step.is_multiple_of(p.stuck_window) {
            if d2_q6(rb.x, rb.y, rb.anchor_x, rb.anchor_y) < p.stuck_d2 {
                rb.stuck = 1;
            }
            rb.anchor_x = rb.x;
            rb.anchor_y = rb.y;
        }
    }
    game.step = step;
    game.outcome = match captured {
        [true, true] => DRAW,
        [true, false] => RED_WINS,
        [false, true] => GREEN_WINS,
        [false, false] if step >= p.max_steps => DRAW,
        _ => RUNNING,
    };
    if captured[0] != captured[1] {
        game.capture_step = step;
    }
}
