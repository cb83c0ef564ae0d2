//! Replays: recorded games, every robot's pose at every step with its wheel commands and, optionally,
//! its 150 readings; and what draws them: a still picture ([`svg`], like the paper's Figure 2b), a
//! self-contained HTML viewer ([`html`]) and an animated GIF ([`gif`]).
//!
//! The file (JSON, version 2) holds the world and the game's geometry once and then the games: per
//! game, frames of poses (frame 0 the start, then one per step played) and, per step, the commands
//! each robot gave from the state before it. Version 1 files (one game, poses only: what `ctf play
//! --replay` wrote before) load as a one-game replay.

pub mod gif;
pub mod html;
pub mod svg;

use crate::config::ValidConfig;
use crate::fixed::{pos_to_f64, ANGLE_ONE_TURN, VAL_ONE};
use crate::game::{Batch, GameSpec, Robot};
use crate::sense::{CLASSES, SECTORS};
use crate::step::{self, RobotTrace};
use crate::world::World;
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const FORMAT: &str = "ctf-evo replay";
pub const VERSION: u32 = 2;

/// A replay file: the world, the geometry, and one or more games of it.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Replay {
    pub format: String,
    pub version: u32,
    pub world_name: String,
    /// The world in its text format, one string per row.
    pub world: Vec<String>,
    pub team_size: usize,
    pub robot_radius: f64,
    pub goal_radius: f64,
    pub capture_radius: f64,
    /// The range finder's range in units, and each sector's direction from the heading in degrees
    /// (the mean of its rays'): what the viewer draws the readings with.
    pub sense_range: f64,
    pub sector_offsets: Vec<f64>,
    pub games: Vec<GameReplay>,
}

/// One recorded game. Robots are red's then green's in every frame.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GameReplay {
    /// The game's number where it was played (`ctf play`'s game i, a tournament's game i).
    pub game: u32,
    pub red: String,
    pub green: String,
    /// Red's goal, green's goal (units).
    pub goals: [[f64; 2]; 2],
    /// "red", "green" or "draw".
    pub outcome: String,
    pub capture_step: Option<u32>,
    /// Per frame, per robot: x, y (units), heading (degrees); frame 0 is the start.
    pub poses: Vec<Vec<[f64; 3]>>,
    /// Per step (one fewer than the frames), per robot: the (left, right) wheel commands in [−1, 1]
    /// given from the state of the frame before. Empty in a version 1 file.
    #[serde(default)]
    pub commands: Vec<Vec<[f64; 2]>>,
    /// Per step, per robot: the 150 readings (Q12, 0 … 4096, index class × 30 + sector) the commands
    /// were computed from; present when recorded with readings. An idle robot senses nothing (zeros).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub readings: Option<Vec<Vec<Vec<u16>>>>,
}

/// A version 1 file: one game, its poses as `frames`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ReplayV1 {
    #[allow(dead_code)]
    format: String,
    #[allow(dead_code)]
    version: u32,
    world_name: String,
    world: Vec<String>,
    team_size: usize,
    robot_radius: f64,
    goal_radius: f64,
    capture_radius: f64,
    goals: [[f64; 2]; 2],
    red: String,
    green: String,
    outcome: String,
    capture_step: Option<u32>,
    frames: Vec<Vec<[f64; 3]>>,
}

fn round4(v: f64) -> f64 {
    (v * 10_000.0).round() / 10_000.0
}

/// Poses of one game's robots as a frame.
pub fn frame(robots: &[Robot]) -> Vec<[f64; 3]> {
    robots
        .iter()
        .map(|r| {
            [round4(pos_to_f64(r.x)), round4(pos_to_f64(r.y)), round4(r.heading as f64 * 360.0 / ANGLE_ONE_TURN as f64)]
        })
        .collect()
}

/// Refuse a replay of `games` games that would not fit in memory: each robot-step of a game that runs
/// to the step limit holds its pose and wheel commands (about 100 bytes with their JSON text), and
/// with `readings` its 150 readings too (about 1,100 bytes).
pub fn ensure_fits(cfg: &ValidConfig, games: u64, readings: bool) -> Result<(), crate::memory::TooLarge> {
    let per_robot_step: u128 = if readings { 1_100 } else { 100 };
    let robot_steps = (cfg.game.max_steps as u128 + 1) * 2 * cfg.game.team_size as u128;
    crate::memory::ensure_fits(games as u128 * robot_steps * per_robot_step, &format!("a replay of {games} games"))
}

/// Which games of a batch to record.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Pick {
    All,
    These(Vec<usize>),
}

impl Pick {
    /// `all`, or a comma-separated list of game numbers (`0,3,7`).
    pub fn parse(s: &str) -> Result<Pick> {
        if s == "all" {
            return Ok(Pick::All);
        }
        let games: Result<Vec<usize>> = s
            .split(',')
            .map(|g| g.trim().parse().with_context(|| format!("replay games {s:?}: expected all or a list like 0,3,7")))
            .collect();
        Ok(Pick::These(games?))
    }

    /// How many games of `n` are picked (numbers past the last included).
    pub fn count(&self, n: u64) -> u64 {
        match self {
            Pick::All => n,
            Pick::These(v) => v.len() as u64,
        }
    }

    /// The games picked of `n`, in order; a number past the last is an error.
    pub fn of(&self, n: usize) -> Result<Vec<usize>> {
        match self {
            Pick::All => Ok((0..n).collect()),
            Pick::These(v) => {
                if let Some(g) = v.iter().find(|&&g| g >= n) {
                    bail!("replay game {g}: there are only {n} games (0 to {})", n - 1);
                }
                Ok(v.clone())
            }
        }
    }
}

/// Play the games `specs` (each with its number and its sides' names) on the CPU reference and record
/// them; `readings` adds every robot's readings at every step. The games are the ones every backend
/// plays (the same step, here with its trace).
pub fn record(
    cfg: &ValidConfig,
    world: &World,
    specs: &[(u32, GameSpec, String, String)],
    readings: bool,
) -> Result<Replay> {
    ensure_fits(cfg, specs.len() as u64, readings)?;
    let batch_specs: Vec<GameSpec> = specs.iter().map(|s| s.1.clone()).collect();
    let mut batch = Batch::new(cfg, std::slice::from_ref(world), &batch_specs)?;
    let per = batch.robots_per_game();
    let mut games: Vec<GameReplay> = specs
        .iter()
        .enumerate()
        .map(|(i, (n, _, red, green))| {
            let g = &batch.games[i];
            GameReplay {
                game: *n,
                red: red.clone(),
                green: green.clone(),
                goals: [0, 1].map(|t| [pos_to_f64(g.goal_x[t]), pos_to_f64(g.goal_y[t])]),
                outcome: String::new(),
                capture_step: None,
                poses: vec![frame(&batch.robots[i * per..(i + 1) * per])],
                commands: vec![],
                readings: readings.then(Vec::new),
            }
        })
        .collect();
    let (sh, mut parts) = step::split_games(&mut batch, None);
    let mut trace: Vec<RobotTrace> = Vec::with_capacity(per);
    for (rec, (g, r, a)) in games.iter_mut().zip(parts.iter_mut()) {
        while g.running() {
            trace.clear();
            step::step_game(&sh, g, r, a, Some(&mut trace));
            rec.poses.push(frame(r));
            rec.commands
                .push(trace.iter().map(|t| [t.motors.0, t.motors.1].map(|m| m as f64 / VAL_ONE as f64)).collect());
            if let Some(rd) = &mut rec.readings {
                rd.push(trace.iter().map(|t| t.readings.iter().map(|&v| v as u16).collect()).collect());
            }
        }
    }
    drop(parts);
    for (rec, res) in games.iter_mut().zip(batch.results()) {
        rec.outcome = res.outcome.name().to_string();
        rec.capture_step = res.capture_step;
    }
    let p = &batch.params;
    let rps = p.rays_per_sector as usize;
    let sector_offsets = (0..SECTORS)
        .map(|s| {
            let sum: f64 = batch.ray_offsets[s * rps..(s + 1) * rps].iter().map(|&o| o as f64).sum();
            round4(sum / rps as f64 * 360.0 / ANGLE_ONE_TURN as f64)
        })
        .collect();
    Ok(Replay {
        format: FORMAT.into(),
        version: VERSION,
        world_name: world.name.clone(),
        world: world.to_text().lines().map(str::to_string).collect(),
        team_size: p.team_size as usize,
        robot_radius: cfg.game.robot_radius,
        goal_radius: cfg.game.goal_radius,
        capture_radius: cfg.game.capture_radius,
        sense_range: cfg.sense.range,
        sector_offsets,
        games,
    })
}

impl Replay {
    /// Read and check a replay file (version 1 or 2); every error names the file.
    pub fn load(path: &Path) -> Result<Replay> {
        let text = std::fs::read_to_string(path).with_context(|| format!("{}: cannot read replay", path.display()))?;
        Replay::parse(&text).with_context(|| format!("{}: not a usable replay", path.display()))
    }

    /// [`Replay::load`] of a file's text.
    pub fn parse(text: &str) -> Result<Replay> {
        #[derive(Deserialize)]
        struct Head {
            format: Option<serde_json::Value>,
            version: Option<serde_json::Value>,
        }
        let head: Head = serde_json::from_str(text).map_err(|e| anyhow::anyhow!("not a replay file: {e}"))?;
        let (format, version) = (head.format.unwrap_or_default(), head.version.unwrap_or_default());
        if format.as_str() != Some(FORMAT) {
            bail!("format {format} is not {FORMAT:?}");
        }
        let r = match version.as_u64() {
            Some(2) => serde_json::from_str::<Replay>(text).map_err(|e| anyhow::anyhow!("not a replay file: {e}"))?,
            Some(1) => {
                let v: ReplayV1 = serde_json::from_str(text).map_err(|e| anyhow::anyhow!("not a replay file: {e}"))?;
                Replay {
                    format: FORMAT.into(),
                    version: VERSION,
                    world_name: v.world_name,
                    world: v.world,
                    team_size: v.team_size,
                    robot_radius: v.robot_radius,
                    goal_radius: v.goal_radius,
                    capture_radius: v.capture_radius,
                    sense_range: crate::config::SenseConfig::default().range,
                    sector_offsets: vec![],
                    games: vec![GameReplay {
                        game: 0,
                        red: v.red,
                        green: v.green,
                        goals: v.goals,
                        outcome: v.outcome,
                        capture_step: v.capture_step,
                        poses: v.frames,
                        commands: vec![],
                        readings: None,
                    }],
                }
            }
            _ => bail!("version {version} is not a replay version this program reads (1 or 2)"),
        };
        r.check()?;
        Ok(r)
    }

    /// The sizes and values agree: every frame holds 2 × team_size robots inside the world, commands
    /// and readings one per step of as many robots, readings 150 values in 0 … 4096.
    fn check(&self) -> Result<()> {
        let world = World::parse(self.world.join("\n").as_bytes(), "the replay's world", &self.world_name)?;
        if !(1..=crate::layout::MAX_TEAM_SIZE as usize).contains(&self.team_size) {
            bail!("team_size = {} is outside 1..={}", self.team_size, crate::layout::MAX_TEAM_SIZE);
        }
        for (k, v) in [("robot_radius", self.robot_radius), ("goal_radius", self.goal_radius)]
            .into_iter()
            .chain([("capture_radius", self.capture_radius), ("sense_range", self.sense_range)])
        {
            if !(v.is_finite() && v > 0.0 && v < 1e3) {
                bail!("{k} = {v} is not a positive size");
            }
        }
        if !self.sector_offsets.is_empty()
            && (self.sector_offsets.len() != SECTORS || self.sector_offsets.iter().any(|o| !o.is_finite()))
        {
            bail!("sector_offsets must hold {SECTORS} finite angles");
        }
        if self.games.is_empty() {
            bail!("no games");
        }
        let n = 2 * self.team_size;
        let inside = |x: f64, y: f64| {
            x.is_finite()
                && y.is_finite()
                && (0.0..=world.width as f64).contains(&x)
                && (0.0..=world.height as f64).contains(&y)
        };
        for (i, g) in self.games.iter().enumerate() {
            let at = |what: String| anyhow::anyhow!("game {i} (number {}): {what}", g.game);
            if g.poses.is_empty() || g.poses.iter().any(|f| f.len() != n) {
                return Err(at(format!("every frame must hold {n} robots (2 × team_size)")));
            }
            if !g.goals.iter().all(|p| inside(p[0], p[1]))
                || !g.poses.iter().flatten().all(|p| inside(p[0], p[1]) && p[2].is_finite())
            {
                return Err(at("a pose or goal lies outside the world".into()));
            }
            if !["red", "green", "draw", ""].contains(&g.outcome.as_str()) {
                return Err(at(format!("outcome {:?} is not red, green or draw", g.outcome)));
            }
            let steps = g.poses.len() - 1;
            if !g.commands.is_empty() {
                if g.commands.len() != steps || g.commands.iter().any(|c| c.len() != n) {
                    return Err(at(format!(
                        "commands must hold {steps} steps of {n} robots, one per frame after the first"
                    )));
                }
                if g.commands.iter().flatten().flatten().any(|c| !(c.is_finite() && c.abs() <= 1.0)) {
                    return Err(at("a wheel command lies outside [-1, 1]".into()));
                }
            }
            if let Some(r) = &g.readings {
                if r.len() != steps || r.iter().any(|s| s.len() != n || s.iter().any(|x| x.len() != CLASSES * SECTORS))
                {
                    return Err(at(format!("readings must hold {steps} steps of {n} robots × 150 values")));
                }
                if r.iter().flatten().flatten().any(|&v| v as i32 > VAL_ONE) {
                    return Err(at("a reading exceeds 4096".into()));
                }
            }
        }
        Ok(())
    }

    /// The replay as JSON (what `ctf play --replay` writes).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a replay serialises")
    }
}
