//! The one configuration of every game and network parameter (docs/USAGE.md), loadable from TOML.
//!
//! Unknown keys and out-of-range values are errors that name the key. [`Config::step_params`] turns
//! the float settings into the integer parameters that the step uses on every backend.

use crate::fixed::{to_geo, to_pos, POS_ONE};
use crate::layout::StepParams;
pub use crate::net::NetConfig;
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

mod evolve;
pub use evolve::{
    ChampionRule, CoevolutionConfig, EvolveConfig, MazeShapes, Method, Mode, NetworkKind, SensorClass, Variation,
};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GameConfig {
    /// Robots per team (1 to 8).
    pub team_size: u32,
    /// Robot radius in world units.
    pub robot_radius: f64,
    /// Goal radius in world units (goals block robots like walls do).
    pub goal_radius: f64,
    /// Wheel speed at motor command 1.0, in units per step.
    pub wheel_speed: f64,
    /// Distance between the wheels, in units.
    pub axle_length: f64,
    /// A robot whose centre is this close to the opponent goal's centre captures it.
    pub capture_radius: f64,
    /// Steps after which an undecided game is a draw.
    pub max_steps: u32,
    /// At the start no robot is within this distance of a goal.
    pub start_goal_clearance: f64,
    /// A robot that moves less than `stuck_distance` over a window of `stuck_window` steps is stuck.
    pub stuck_window: u32,
    pub stuck_distance: f64,
}

impl Default for GameConfig {
    fn default() -> Self {
        GameConfig {
            team_size: 3,
            robot_radius: 0.35,
            goal_radius: 0.35,
            wheel_speed: 0.08,
            axle_length: 0.7,
            capture_radius: 1.0,
            max_steps: 1000,
            start_goal_clearance: 2.0,
            stuck_window: 50,
            stuck_distance: 0.25,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SenseConfig {
    /// Range of the range finder, in units (the readings are proximities (R - t)/R).
    pub range: f64,
    /// Rays per sector (30 sectors over 180°; the network always sees 30 sectors per class).
    pub rays_per_sector: u32,
}

impl Default for SenseConfig {
    fn default() -> Self {
        SenseConfig { range: 12.0, rays_per_sector: 2 }
    }
}

/// Mutation probabilities (docs/DESIGN.md, "Networks"), applied once per offspring in this order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MutationConfig {
    /// Probability that each weight is perturbed.
    pub weight_rate: f64,
    /// Standard deviation of a weight perturbation.
    pub weight_sigma: f64,
    pub add_connection: f64,
    pub remove_connection: f64,
    /// Add a neuron by splitting a connection.
    pub add_neuron: f64,
    pub remove_neuron: f64,
    /// Probability of one sector-coherent mutation per offspring (`mutate::perturb_sectors`): a smooth
    /// function of the sector angle, mirrored between the motors, added to every sector of one reading
    /// class (or to the bias), so a change acts on the whole field of view at once. 0 (off) by default.
    pub sector: f64,
    /// Amplitude (standard deviation) of a sector-coherent mutation.
    pub sector_sigma: f64,
}

impl Default for MutationConfig {
    fn default() -> Self {
        MutationConfig {
            weight_rate: 0.1,
            weight_sigma: 0.3,
            add_connection: 0.3,
            remove_connection: 0.2,
            add_neuron: 0.1,
            remove_neuron: 0.05,
            sector: 0.0,
            sector_sigma: 0.3,
        }
    }
}

/// The bimodal fitness (the paper's equations 1–3 and Table 1).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FitnessConfig {
    /// α·D: α = alpha_d / D, so a team that never leaves its start scores -alpha_d per game (1 by default).
    pub alpha_d: f64,
    /// s: penalty when a robot of the team got stuck.
    pub stuck_penalty: f64,
    /// m: penalty when the team's network saturated a motor command.
    pub saturation_penalty: f64,
    pub win_win: f64,
    pub win_draw: f64,
    pub win_lose: f64,
}

impl Default for FitnessConfig {
    fn default() -> Self {
        FitnessConfig {
            alpha_d: 1.0,
            stuck_penalty: 0.5,
            saturation_penalty: 0.5,
            win_win: 3.0,
            win_draw: 1.0,
            win_lose: 0.5,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    pub game: GameConfig,
    pub sense: SenseConfig,
    pub net: NetConfig,
    pub mutation: MutationConfig,
    pub fitness: FitnessConfig,
    pub evolve: EvolveConfig,
    pub coevolution: CoevolutionConfig,
}

fn check(key: &str, v: f64, lo: f64, hi: f64) -> Result<()> {
    if !(v.is_finite() && v >= lo && v <= hi) {
        bail!("{key} = {v} is out of range: it must be in [{lo}, {hi}]");
    }
    Ok(())
}

/// A config whose every value was checked (`Config::validated`). The batch, evolution and the run
/// directory take only this, so a config is checked once, where it is made (a file read, the command
/// line's values applied), and nothing downstream checks it again. It derefs to the [`Config`]; a
/// changed value needs a new one ([`ValidConfig::into_inner`], then [`Config::validated`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(transparent)]
pub struct ValidConfig(Config);

impl std::ops::Deref for ValidConfig {
    type Target = Config;
    fn deref(&self) -> &Config {
        &self.0
    }
}

impl Default for ValidConfig {
    fn default() -> Self {
        Config::default().validated().expect("the defaults are valid")
    }
}

impl ValidConfig {
    pub fn into_inner(self) -> Config {
        self.0
    }
}

impl Config {
    /// Read a TOML config without checking its values (for values still to be overridden); the error
    /// names the file and the key.
    pub fn read(path: &Path) -> Result<Config> {
        let text = std::fs::read_to_string(path).with_context(|| format!("{}: cannot read config", path.display()))?;
        toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.to_string().trim_end()))
    }

    /// Read a run's own config (`config.toml`, as a run writes it: every key), with the keys it lacks
    /// given the values they had before they existed (a run directory of an older version): no
    /// generated mazes (`coevolution.generated_mazes` = 0, `maze_shapes` = "world-7"); the others
    /// have their defaults, which they had then too.
    pub fn read_run(path: &Path) -> Result<Config> {
        let mut cfg = Config::read(path)?;
        let text = std::fs::read_to_string(path)?;
        let table: toml::Table = toml::from_str(&text)?;
        cfg.older_defaults(|key| {
            table.get("coevolution").and_then(|c| c.as_table()).is_some_and(|c| c.contains_key(key))
        });
        Ok(cfg)
    }

    /// The values of the coevolution keys that `has` says a config written by an older version lacks,
    /// as they were then (see [`Config::read_run`]).
    pub fn older_defaults(&mut self, has: impl Fn(&str) -> bool) {
        if !has("generated_mazes") {
            self.coevolution.generated_mazes = 0;
        }
        if !has("maze_shapes") {
            self.coevolution.maze_shapes = MazeShapes::World7;
        }
    }

    /// Read and check a TOML config; the error names the file and the key.
    pub fn load(path: &Path) -> Result<ValidConfig> {
        Config::read(path)?.validated().with_context(|| format!("{}: invalid config", path.display()))
    }

    /// This config, checked.
    pub fn validated(&self) -> Result<ValidConfig> {
        self.validate()?;
        Ok(ValidConfig(self.clone()))
    }

    /// Every bound here keeps an integer intermediate of the step below 2^31 (docs/NUMERICS.md).
    fn validate(&self) -> Result<()> {
        let g = &self.game;
        check("game.team_size", g.team_size as f64, 1.0, crate::layout::MAX_TEAM_SIZE as f64)?;
        check("game.robot_radius", g.robot_radius, 0.1, 0.49)?;
        check("game.goal_radius", g.goal_radius, 0.1, 0.49)?;
        check("game.wheel_speed", g.wheel_speed, 0.001, 0.25)?;
        check("game.axle_length", g.axle_length, 0.3, 2.0)?;
        check("game.capture_radius", g.capture_radius, 0.0, 4.0)?;
        if g.capture_radius <= g.robot_radius + g.goal_radius {
            bail!(
                "game.capture_radius = {} must exceed robot_radius + goal_radius = {} or no robot can ever capture",
                g.capture_radius,
                g.robot_radius + g.goal_radius
            );
        }
        check("game.max_steps", g.max_steps as f64, 1.0, 100_000.0)?;
        check("game.start_goal_clearance", g.start_goal_clearance, 0.0, 16.0)?;
        check("game.stuck_window", g.stuck_window as f64, 1.0, 10_000.0)?;
        check("game.stuck_distance", g.stuck_distance, 0.0, 16.0)?;
        check("sense.range", self.sense.range, 1.0, 30.0)?;
        check(
            "sense.rays_per_sector",
            self.sense.rays_per_sector as f64,
            1.0,
            crate::layout::MAX_RAYS_PER_SECTOR as f64,
        )?;
        check("net.max_hidden", self.net.max_hidden as f64, 0.0, crate::net::MAX_HIDDEN as f64)?;
        check("net.max_connections", self.net.max_connections as f64, 1.0, crate::net::MAX_CONNECTIONS as f64)?;
        let m = &self.mutation;
        for (k, v) in [
            ("mutation.weight_rate", m.weight_rate),
            ("mutation.add_connection", m.add_connection),
            ("mutation.remove_connection", m.remove_connection),
            ("mutation.add_neuron", m.add_neuron),
            ("mutation.remove_neuron", m.remove_neuron),
            ("mutation.sector", m.sector),
        ] {
            check(k, v, 0.0, 1.0)?;
        }
        check("mutation.weight_sigma", m.weight_sigma, 0.0, 8.0)?;
        check("mutation.sector_sigma", m.sector_sigma, 0.0, 8.0)?;
        let f = &self.fitness;
        for (k, v) in [
            ("fitness.alpha_d", f.alpha_d),
            ("fitness.stuck_penalty", f.stuck_penalty),
            ("fitness.saturation_penalty", f.saturation_penalty),
        ] {
            check(k, v, 0.0, 100.0)?;
        }
        for (k, v) in
            [("fitness.win_win", f.win_win), ("fitness.win_draw", f.win_draw), ("fitness.win_lose", f.win_lose)]
        {
            check(k, v, 0.0, 1000.0)?;
        }
        let e = &self.evolve;
        if e.population < 4 || !e.population.is_multiple_of(2) {
            bail!(
                "evolve.population = {} must be even and at least 4 (individuals play in pairs, half survive)",
                e.population
            );
        }
        check("evolve.population", e.population as f64, 4.0, 1_000_000.0)?;
        check("evolve.generations", e.generations as f64, 1.0, 10_000_000.0)?;
        check("evolve.graduation_fraction", e.graduation_fraction, 0.0, 1.0)?;
        check("evolve.checkpoint_every", e.checkpoint_every as f64, 1.0, 1_000_000.0)?;
        check("evolve.initial_hidden_max", e.initial_hidden_max as f64, 0.0, self.net.max_hidden as f64)?;
        check("evolve.initial_connections", e.initial_connections as f64, 0.0, self.net.max_connections as f64)?;
        for (i, c) in e.initial_wiring.iter().enumerate() {
            if e.initial_wiring[..i].contains(c) {
                bail!("evolve.initial_wiring names {} twice", serde_json::to_string(c).unwrap_or_default());
            }
        }
        let wired = e.initial_connections as usize + 4 + 2 * crate::sense::SECTORS * e.initial_wiring.len();
        if wired > self.net.max_connections as usize {
            bail!(
                "evolve.initial_connections = {} and {} classes of evolve.initial_wiring give up to {wired} connections, above net.max_connections = {}",
                e.initial_connections,
                e.initial_wiring.len(),
                self.net.max_connections
            );
        }
        check("evolve.pairs_per_generation", e.pairs_per_generation as f64, 1.0, 100.0)?;
        check("evolve.champion_games", e.champion_games as f64, 0.0, 100_000.0)?;
        check("evolve.maze_layouts", e.maze_layouts as f64, 1.0, crate::world::maze_layouts().len() as f64)?;
        let c = &self.coevolution;
        check("coevolution.peers", c.peers as f64, 1.0, 64.0)?;
        if e.method == Method::Coevolution && c.peers >= e.population {
            bail!(
                "coevolution.peers = {} must be below evolve.population = {}: an individual has only {} distinct peers",
                c.peers,
                e.population,
                e.population - 1
            );
        }
        check("coevolution.hall_opponents", c.hall_opponents as f64, 0.0, 64.0)?;
        check("coevolution.capture_bonus", c.capture_bonus, 0.0, 100.0)?;
        check("coevolution.saturation_penalty", c.saturation_penalty, 0.0, 100.0)?;
        check("coevolution.approach_bonus", c.approach_bonus, 0.0, 100.0)?;
        check("coevolution.generated_mazes", c.generated_mazes as f64, 0.0, 64.0)?;
        check("coevolution.panel_size", c.panel_size as f64, 1.0, 256.0)?;
        check("coevolution.panel_pairs", c.panel_pairs as f64, 1.0, 1000.0)?;
        check("coevolution.finalists", c.finalists as f64, 1.0, 100_000.0)?;
        check("coevolution.progress_every", c.progress_every as f64, 0.0, 1_000_000.0)?;
        check("coevolution.progress_games", c.progress_games as f64, 2.0, 100_000.0)?;
        check("coevolution.initial_sector_mutations", c.initial_sector_mutations as f64, 0.0, 10_000.0)?;
        check("coevolution.hidden_rate", c.hidden_rate, 0.0, 1.0)?;
        check("coevolution.role_rate", c.role_rate, 0.0, 1.0)?;
        if c.role_rate > 0.0 && c.variation != Variation::Sector {
            bail!(
                "coevolution.role_rate = {} needs coevolution.variation = \"sector\" (the role mutation is one of \
                 the sector-coherent operators)",
                c.role_rate
            );
        }
        if c.network != NetworkKind::Linear && c.variation != Variation::Sector {
            bail!(
                "coevolution.network = \"{}\" needs coevolution.variation = \"sector\" (its hidden pairs are made by \
                 the sector-coherent operators)",
                c.network.name()
            );
        }
        if c.network != NetworkKind::Linear && self.net.max_hidden < 2 {
            bail!(
                "coevolution.network = \"{}\" needs net.max_hidden of at least 2 (one mirrored pair)",
                c.network.name()
            );
        }
        if !c.progress_games.is_multiple_of(2) {
            bail!("coevolution.progress_games = {} must be even (colours alternate)", c.progress_games);
        }
        Ok(())
    }

    /// The integer parameters of the step (identical on every backend).
    pub fn step_params(&self) -> StepParams {
        let g = &self.game;
        let speed = to_pos(g.wheel_speed);
        let n_rays = crate::sense::SECTORS as u32 * self.sense.rays_per_sector;
        StepParams {
            team_size: g.team_size,
            max_steps: g.max_steps,
            robot_radius: to_geo(g.robot_radius),
            goal_radius: to_geo(g.goal_radius),
            capture_radius: to_geo(g.capture_radius),
            wheel_speed: speed,
            // binary-angle units per Q16 unit of wheel-speed difference, Q16: 65536 / (2π L) · 65536 / 65536
            rot_mul: (POS_ONE as f64 / (2.0 * std::f64::consts::PI * g.axle_length)).round() as i32,
            stuck_window: g.stuck_window,
            // compared with squared Q6 displacements
            stuck_d2: ((g.stuck_distance * 64.0).round() as i32).pow(2),
            range: to_geo(self.sense.range),
            inv_range: ((1i64 << 28) as f64 / to_geo(self.sense.range) as f64).round() as i32,
            n_rays,
            rays_per_sector: self.sense.rays_per_sector,
            _pad: [0; 3],
        }
    }
}

/// The keys whose values differ between two values of one type (configs, sweeps), as
/// "key = a LABEL, b now", keys dotted (`coevolution.generated_mazes`).
pub fn differences<T: serde::Serialize>(a: &T, b: &T, label: &str) -> Vec<String> {
    fn flat(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, String)>) {
        match v {
            serde_json::Value::Object(m) => m
                .iter()
                .for_each(|(k, v)| flat(&if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") }, v, out)),
            _ => out.push((prefix.to_string(), v.to_string())),
        }
    }
    let (mut fa, mut fb) = (Vec::new(), Vec::new());
    flat("", &serde_json::to_value(a).unwrap_or_default(), &mut fa);
    flat("", &serde_json::to_value(b).unwrap_or_default(), &mut fb);
    fa.iter()
        .zip(fb.iter())
        .filter(|(x, y)| x.1 != y.1)
        .map(|(x, y)| format!("{} = {} {label}, {} now", x.0, x.1, y.1))
        .collect()
}
