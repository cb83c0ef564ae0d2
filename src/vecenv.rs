//! Games stepped one step at a time with some sides driven from outside the engine: the core of the
//! Python environments (python/). `N` games of one world; each side is an engine controller (kb, idle,
//! oracle, a genome) or *driven*: after every step its robots' 150 readings are written into the caller's
//! buffer, and before the next their wheel commands are read from the caller's array.
//!
//! A step is the reference step ([`step::think`], [`step::resolve`]) with the driven robots'
//! commands in place of their controller's, so a game whose driven side is given what kb would
//! command from the readings is the CLI's game (tests/vecenv.rs). Episode `e` of game `i` starts
//! from `derive(seed, e·N + i)`: episode 0 of the games are `ctf play --seed SEED`'s games 0 … N−1.

use crate::config::ValidConfig;
use crate::fixed::VAL_ONE;
use crate::game::{self, closer_than, Batch, Controller, Game, GameSpec, Robot};
use crate::lanes::vector::I32s;
use crate::lanes::{self, LaneTables, LaneWork, SimdPath};
use crate::layout::MAX_ROBOTS;
use crate::net::NET_VALUES;
use crate::net::N_READINGS;
use crate::result::Winner;
use crate::result::{GameResult, TeamRecord};
use crate::rng::derive;
use crate::step::{self, GamePart, Shared};
use crate::world::World;
use crate::{evolve::fitness, sense};
use anyhow::{bail, ensure, Result};
use rayon::prelude::*;

/// Who plays a side of the games.
#[derive(Debug, Clone)]
pub enum Side {
    Engine(Controller),
    /// Commands from the caller, readings to the caller.
    Driven,
}

/// Where the driven robots' readings go: as f32 in [0, 1] (the Q12 reading / 4096, exact) or as the
/// raw Q12 integers in [0, 4096]. Laid out game by game, robot by robot (red's driven robots, then
/// green's), 150 readings each.
pub enum Obs<'a> {
    Unit(&'a mut [f32]),
    Q12(&'a mut [i32]),
}

impl Obs<'_> {
    /// The same buffer, borrowed again (to step several times into it).
    pub fn reborrow(&mut self) -> Obs<'_> {
        match self {
            Obs::Unit(o) => Obs::Unit(o),
            Obs::Q12(o) => Obs::Q12(o),
        }
    }
}

/// What a step says of each game, written into the caller's arrays (`goal_dist` two per game, red's
/// then green's; the others one per game).
pub struct Events<'a> {
    /// After the step: 0 running, 1 red won, 2 green won, 3 draw.
    pub outcome: &'a mut [u8],
    /// The game ended at this step by a capture (one team's, or both teams' at once: a draw).
    pub terminated: &'a mut [bool],
    /// The game ended at this step at the step limit.
    pub truncated: &'a mut [bool],
    /// The game began a new episode at this step (autoreset): no move was made.
    pub restarted: &'a mut [bool],
    /// Per team, the distance in units from the opponent goal's centre to the team's nearest robot.
    pub goal_dist: &'a mut [f32],
    /// Per team, the step's [`reward`].
    pub reward: &'a mut [f32],
}

impl Events<'_> {
    /// The same arrays, borrowed again (to step several times into them).
    pub fn reborrow(&mut self) -> Events<'_> {
        Events {
            outcome: self.outcome,
            terminated: self.terminated,
            truncated: self.truncated,
            restarted: self.restarted,
            goal_dist: self.goal_dist,
            reward: self.reward,
        }
    }
}

/// The default reward of a team for one step of its game: +1 for the capture that won the game, −1
/// for the capture that lost it (0 to both when both teams capture at once, a draw), plus `shaping` ×
/// how much nearer the team's nearest robot came to the goal it attacks (`before − after`, units);
/// 0 at a step that began a new episode.
pub fn reward(
    outcome: u8,
    terminated: bool,
    restarted: bool,
    before: [f32; 2],
    after: [f32; 2],
    shaping: f32,
) -> [f32; 2] {
    if restarted {
        return [0.0; 2];
    }
    let won = |t: usize| terminated && Winner::of_code(outcome as u32) == Some(Winner::team(t));
    [0, 1].map(|t| {
        let capture = won(t) as i32 - won(1 - t) as i32;
        let approach = if shaping != 0.0 { shaping * (before[t] - after[t]) } else { 0.0 };
        capture as f32 + approach
    })
}

/// `N` games of one world stepped one step at a time ([the module](self)).
pub struct VecGames {
    cfg: ValidConfig,
    world: World,
    driven: [bool; 2],
    batch: Batch,
    tables: Option<LaneTables>,
    path: SimdPath,
    pool: Option<rayon::ThreadPool>,
    seed: u64,
    episodes: Vec<u64>,
    autoreset: bool,
    shaping: f32,
    /// Each game's [`Events::goal_dist`] after the last reset or step: the `before` of the next reward.
    prev_goal: Vec<[f32; 2]>,
}

/// A driven robot's command: clamped to [-1, 1] and rounded to Q12 (to nearest, halves away from
/// zero); a command outside [-1, 1] saturates, as a network output does.
pub fn command_q12(a: f32) -> (i32, bool) {
    ((a.clamp(-1.0, 1.0) * VAL_ONE as f32).round() as i32, a.abs() > 1.0)
}

/// How [`VecGames`] runs its games.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// The starts' seed until the first [`VecGames::reset`] (see [the module](self)).
    pub seed: u64,
    /// Threads of the games' own pool; `None` uses rayon's global pool.
    pub threads: Option<usize>,
    pub path: SimdPath,
    /// A game that ended begins its next episode at the next step instead of moving (gymnasium's
    /// next-step autoreset); without, it stays ended until [`VecGames::reset`].
    pub autoreset: bool,
    /// The weight of the approach term of [`reward`].
    pub shaping: f32,
}

impl Default for Options {
    /// Seed 0, rayon's global pool, the widest SIMD path, autoreset, no shaping.
    fn default() -> Self {
        Options { seed: 0, threads: None, path: SimdPath::best(), autoreset: true, shaping: 0.0 }
    }
}

impl VecGames {
    /// `games` games of `world`, `sides` red then green.
    pub fn new(cfg: ValidConfig, world: World, sides: [Side; 2], games: usize, opts: Options) -> Result<VecGames> {
        let Options { seed, threads, path, autoreset, shaping } = opts;
        ensure!(shaping.is_finite(), "shaping must be a finite number (got {shaping})");
        ensure!(games >= 1, "at least one game is needed (got 0)");
        ensure!(path.available(), "SIMD path {path} is not available on this machine");
        let ctrl = |s: &Side| match s {
            Side::Engine(c) => c.clone(),
            Side::Driven => Controller::Idle,
        };
        let (red, green) = (ctrl(&sides[0]), ctrl(&sides[1]));
        let specs: Vec<GameSpec> = (0..games as u64)
            .map(|i| GameSpec { world: 0, start_seed: derive(seed, i), red: red.clone(), green: green.clone() })
            .collect();
        let batch = Batch::new(&cfg, std::slice::from_ref(&world), &specs)?;
        let pool = match threads {
            Some(0) => bail!("threads must be at least 1"),
            Some(n) => Some(rayon::ThreadPoolBuilder::new().num_threads(n).build()?),
            None => None,
        };
        let tables = (path != SimdPath::Scalar).then(|| LaneTables::of(&batch));
        let driven = [matches!(sides[0], Side::Driven), matches!(sides[1], Side::Driven)];
        let prev_goal = vec![[0.0; 2]; games];
        Ok(VecGames {
            cfg,
            world,
            driven,
            batch,
            tables,
            path,
            pool,
            seed,
            episodes: vec![0; games],
            autoreset,
            shaping,
            prev_goal,
        })
    }

    pub fn games(&self) -> usize {
        self.batch.games.len()
    }

    pub fn team_size(&self) -> usize {
        self.batch.params.team_size as usize
    }

    /// Which sides are driven (red, green).
    pub fn driven(&self) -> [bool; 2] {
        self.driven
    }

    /// Driven robots per game: the length of a game's block of observations (× 150) and commands (× 2).
    pub fn driven_robots(&self) -> usize {
        self.driven.iter().filter(|&&d| d).count() * self.team_size()
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    pub fn config(&self) -> &ValidConfig {
        &self.cfg
    }

    /// The games' state (for hashes and inspection).
    pub fn batch(&self) -> &Batch {
        &self.batch
    }

    /// The episode each game is in (0 for the first).
    pub fn episodes(&self) -> &[u64] {
        &self.episodes
    }

    /// Every game begun again as episode 0 from `seed`, and the driven robots' readings written to `obs`.
    pub fn reset(&mut self, seed: u64, obs: Obs) -> Result<()> {
        self.check_obs(&obs)?;
        // every start first (the fallible part), so that an error leaves the games as they were
        let starts = (0..self.games() as u64)
            .map(|i| crate::start::make_start(&self.world, &self.cfg.game, derive(seed, i)))
            .collect::<Result<Vec<_>>>()?;
        for (i, start) in starts.iter().enumerate() {
            self.batch.restart(i, start);
        }
        self.seed = seed;
        self.episodes.fill(0);
        let mut ev = None;
        self.run(None, obs, &mut ev)
    }

    /// One step of every game: driven robots take `actions` (two per driven robot, in the order of
    /// the observations: left then right wheel), the others their controllers' commands; then the
    /// driven robots' readings of the new state go to `obs` and what happened to `ev`. An action
    /// that is NaN, or arrays of the wrong length, are refused before any game moves.
    pub fn step(&mut self, actions: &[f32], obs: Obs, ev: Events) -> Result<()> {
        let (n, r) = (self.games(), self.driven_robots());
        ensure!(actions.len() == n * r * 2, "actions: {} values, expected {n} games × {r} robots × 2", actions.len());
        if let Some(i) = actions.iter().position(|a| a.is_nan()) {
            bail!("actions: value {i} (game {}, robot {}) is NaN", i / (2 * r), i / 2 % r);
        }
        self.check_obs(&obs)?;
        for (name, len, want) in [
            ("outcome", ev.outcome.len(), n),
            ("terminated", ev.terminated.len(), n),
            ("truncated", ev.truncated.len(), n),
            ("restarted", ev.restarted.len(), n),
            ("goal_dist", ev.goal_dist.len(), 2 * n),
            ("reward", ev.reward.len(), 2 * n),
        ] {
            ensure!(len == want, "{name}: {len} values, expected {want}");
        }
        let mut ev = Some(ev);
        self.run(Some(actions), obs, &mut ev)
    }

    fn check_obs(&self, obs: &Obs) -> Result<()> {
        let want = self.games() * self.driven_robots() * N_READINGS;
        let len = match obs {
            Obs::Unit(o) => o.len(),
            Obs::Q12(o) => o.len(),
        };
        ensure!(len == want, "observations: {len} values, expected {want}");
        Ok(())
    }

    /// With `actions`, a step of every game; without, only the readings of the present state.
    fn run(&mut self, actions: Option<&[f32]>, obs: Obs, ev: &mut Option<Events>) -> Result<()> {
        let (n, r) = (self.games(), self.driven_robots());
        let per_obs = r * N_READINGS;
        let chunks: Vec<Obs> = match obs {
            Obs::Unit(o) => o.chunks_mut(per_obs.max(1)).map(Obs::Unit).collect(),
            Obs::Q12(o) => o.chunks_mut(per_obs.max(1)).map(Obs::Q12).collect(),
        };
        // with no driven robot there is nothing to observe: one empty chunk a game
        let chunks: Vec<Obs> = if per_obs == 0 { (0..n).map(|_| Obs::Q12(&mut [])).collect() } else { chunks };
        // where ended games begin again: their next start, made before the parallel part
        let mut starts: Vec<Option<crate::start::Start>> = vec![None; n];
        if actions.is_some() && self.autoreset {
            for (i, g) in self.batch.games.iter().enumerate() {
                if !g.running() {
                    let seed = derive(self.seed, (self.episodes[i] + 1) * n as u64 + i as u64);
                    starts[i] = Some(crate::start::make_start(&self.world, &self.cfg.game, seed)?);
                }
            }
            for (i, s) in starts.iter().enumerate() {
                self.episodes[i] += s.is_some() as u64;
                // an oracle side's field for the new goals, made here: the parallel part only reads them
                if let Some(s) = s {
                    self.batch.retarget_oracles(i, s);
                }
            }
        }
        let (driven, path) = (self.driven, self.path);
        let (sh, parts) = step::split_games(&mut self.batch, self.tables.as_ref());
        let work = parts.into_par_iter().zip(chunks).zip(starts).enumerate().map(|(i, ((part, obs), start))| {
            let acts = actions.map(|a| &a[i * r * 2..(i + 1) * r * 2]);
            lanes::dispatch(path, GameStep { sh: &sh, part, driven, actions: acts, obs, start })
        });
        let done: Vec<Done> = match &self.pool {
            Some(p) => p.install(|| work.collect()),
            None => work.collect(),
        };
        for (i, d) in done.iter().enumerate() {
            if let Some(ev) = ev {
                let outcome = d.outcome as u8;
                let r = reward(outcome, d.terminated, d.restarted, self.prev_goal[i], d.goal_dist, self.shaping);
                ev.outcome[i] = outcome;
                ev.terminated[i] = d.terminated;
                ev.truncated[i] = d.truncated;
                ev.restarted[i] = d.restarted;
                ev.goal_dist[2 * i..2 * i + 2].copy_from_slice(&d.goal_dist);
                ev.reward[2 * i..2 * i + 2].copy_from_slice(&r);
            }
            self.prev_goal[i] = d.goal_dist;
        }
        Ok(())
    }

    /// Per game, per team (red, green): [`Events::goal_dist`] of the state now.
    pub fn goal_dist(&self) -> Vec<[f32; 2]> {
        let per = self.batch.robots_per_game();
        self.batch.games.iter().zip(self.batch.robots.chunks(per)).map(|(g, r)| goal_dist(g, r)).collect()
    }

    /// What every game says now (for a game that ended: its result).
    pub fn results(&self) -> Vec<GameResult> {
        self.batch.results()
    }

    /// Mode 1 of the bimodal fitness for one team's game ([`fitness::mode1_game`] with this world's
    /// competence distance and the config's penalties): `F_dist − s·[stuck] − m·[saturated]`.
    pub fn mode1(&self, team: &TeamRecord) -> f64 {
        fitness::mode1_game(team, self.world.min_competence_distance(), &self.cfg.fitness)
    }
}

/// Per team (red, green), the distance in units from the centre of the goal it attacks to its nearest robot.
fn goal_dist(g: &Game, robots: &[Robot]) -> [f32; 2] {
    let k = robots.len() / 2;
    let unit = (1u32 << crate::fixed::POS_SHIFT) as f64;
    [0, 1].map(|t| {
        let (gx, gy) = (g.goal_x[1 - t] as f64, g.goal_y[1 - t] as f64);
        robots[t * k..(t + 1) * k]
            .iter()
            .map(|rb| ((rb.x as f64 - gx).hypot(rb.y as f64 - gy) / unit) as f32)
            .fold(f32::INFINITY, f32::min)
    })
}

/// What one game's step left for the events.
struct Done {
    outcome: u32,
    terminated: bool,
    truncated: bool,
    restarted: bool,
    goal_dist: [f32; 2],
}

/// One game's step (or, without actions, its readings only), as lane work.
struct GameStep<'s, 'a, 'g> {
    sh: &'s Shared<'a>,
    part: GamePart<'g>,
    driven: [bool; 2],
    actions: Option<&'g [f32]>,
    obs: Obs<'g>,
    start: Option<crate::start::Start>,
}

impl LaneWork for GameStep<'_, '_, '_> {
    type Output = Done;

    #[inline(always)]
    fn run<V: I32s>(self) -> Done {
        let GameStep { sh, part: (g, robots, acts), driven, actions, mut obs, start } = self;
        let p = sh.params;
        let k = p.team_size as usize;
        let mut vals = [0i32; NET_VALUES];
        let (mut terminated, mut truncated, mut restarted) = (false, false, false);
        if let Some(s) = &start {
            crate::start::restart_game(g, robots, acts, s);
            restarted = true;
        } else if let Some(a) = actions.filter(|_| g.running()) {
            let mut proposals = [(0i32, 0i32, 0i32); MAX_ROBOTS as usize];
            let mut saturated = [false; MAX_ROBOTS as usize];
            let mut at = 0;
            for i in 0..robots.len() {
                if driven[i / k] {
                    let ((left, ls), (right, rs)) = (command_q12(a[2 * at]), command_q12(a[2 * at + 1]));
                    at += 1;
                    proposals[i] = game::propose(p, &robots[i], left, right);
                    saturated[i] = ls || rs;
                } else {
                    (proposals[i], saturated[i]) = step::think::<V>(sh, g, robots, i, acts, &mut vals, None);
                }
            }
            let n = robots.len();
            step::resolve(sh, g, robots, &proposals[..n], &saturated[..n]);
            if let Some(winner) = g.winner() {
                let captured = |t: usize| {
                    robots[t * k..(t + 1) * k].iter().any(|rb| {
                        closer_than(rb.x >> 6, rb.y >> 6, g.goal_x[1 - t] >> 6, g.goal_y[1 - t] >> 6, p.capture_radius)
                    })
                };
                terminated = winner != Winner::Draw || captured(0);
                truncated = !terminated;
            }
        }
        // the driven robots' readings of the state now
        let mut at = 0;
        for i in 0..robots.len() {
            if !driven[i / k] {
                continue;
            }
            let out = &mut vals[..N_READINGS];
            match sh.lanes {
                Some(t) if V::N > 1 => lanes::sense::sense::<V>(p, t, g, robots, i, out),
                _ => sense::sense(p, &sh.worlds[g.world as usize], sh.cells, g, robots, i, sh.ray_offsets, out),
            }
            let span = at * N_READINGS..(at + 1) * N_READINGS;
            match &mut obs {
                Obs::Unit(o) => {
                    for (d, &v) in o[span].iter_mut().zip(out.iter()) {
                        *d = v as f32 / VAL_ONE as f32;
                    }
                }
                Obs::Q12(o) => o[span].copy_from_slice(out),
            }
            at += 1;
        }
        Done { outcome: g.outcome, terminated, truncated, restarted, goal_dist: goal_dist(g, robots) }
    }
}
