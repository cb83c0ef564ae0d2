//! The evolution's part of the configuration: `[evolve]` (population, schedule, method, initial
//! networks) and `[coevolution]` (the coevolution method's options), with their enums. Checked with the
//! rest in [`super::Config::validated`].

use anyhow::{bail, Result};
use serde::{Deserialize, Serialize};

/// A class of readings (docs/DESIGN.md, "Sensing"; src/sense.rs), as named in a config.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SensorClass {
    Wall,
    Teammate,
    Opponent,
    OwnGoal,
    OpponentGoal,
}

impl SensorClass {
    /// The class's index in the readings (reading `index · 30 + sector`).
    pub fn index(self) -> usize {
        match self {
            SensorClass::Wall => crate::sense::WALL,
            SensorClass::Teammate => crate::sense::TEAMMATE,
            SensorClass::Opponent => crate::sense::OPPONENT,
            SensorClass::OwnGoal => crate::sense::OWN_GOAL,
            SensorClass::OpponentGoal => crate::sense::OPPONENT_GOAL,
        }
    }
}

/// The evolutionary run (docs/DESIGN.md, "Fitness and evolution").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EvolveConfig {
    /// Population size (even, at least 4). 100 for the coevolution default (each individual plays 6
    /// games a generation, 400 games in all); the paper method's reproduction uses 400 (`--pop 400`:
    /// at 40 no run's best beat kb, at 400 two of four did; docs/REPRODUCTION.md).
    pub population: u32,
    pub generations: u32,
    /// "incremental" (worlds 01 → 07, then again) or "all-in-one" (world 07 throughout).
    pub mode: Mode,
    pub seed: u64,
    /// Incremental: graduate to the next world when the games with a winner reach this fraction.
    pub graduation_fraction: f64,
    /// Write a checkpoint every this many generations (and at the end, and on Ctrl-C).
    pub checkpoint_every: u32,
    /// Initial random networks: 0 to this many hidden neurons.
    pub initial_hidden_max: u32,
    /// Initial random networks: about this many connections (± 4); 0: none, not even from the bias.
    pub initial_connections: u32,
    /// Reading classes whose every sector the initial networks read: for each class listed, a
    /// connection from each of its 30 readings to each motor output, weight uniform in [−2, 2], on top
    /// of `initial_connections`. Empty (the paper's random networks) by default.
    pub initial_wiring: Vec<SensorClass>,
    /// How many layouts of world 7 (07-maze, 07-maze-b, …) the last stage trains on; each reciprocal
    /// pair draws one. 1 is the paper's single world.
    pub maze_layouts: u32,
    /// Reciprocal pairs each pair of individuals plays per generation, each on its own start. 1 is the
    /// paper's tournament; more integrate fitness over more games (its proposed further work).
    pub pairs_per_generation: u32,
    /// `method = "paper"`, or `coevolution` with `champion = "kb"`: at the end of a run, every member of
    /// the final population (and the fittest genome so far) plays this many games against the
    /// knowledge-based controller in world 07 (a validation set of starts, not the evaluation world's);
    /// the best record is written as `champion.json`. 0: no champion.
    pub champion_games: u32,
    /// "paper": the paper's pipeline (one random peer, Table 1, the kb-validated champion, the original
    /// CSV columns); "coevolution": the options of the `[coevolution]` section.
    pub method: Method,
}

/// The world schedule: incremental (01 → 07, then 01 again) or all-in-one (07 only).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Mode {
    Incremental,
    AllInOne,
}

impl Mode {
    /// A mode named on the command line or in a sweep file.
    pub fn parse(s: &str) -> Result<Mode> {
        match s {
            "incremental" => Ok(Mode::Incremental),
            "all-in-one" => Ok(Mode::AllInOne),
            _ => bail!("evolve.mode = {s:?} is unknown: expected \"incremental\" or \"all-in-one\""),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Mode::Incremental => "incremental",
            Mode::AllInOne => "all-in-one",
        }
    }
}

/// Which evolutionary pipeline a run uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// One reciprocal pair against one random peer per generation, Table 1, the champion picked by games
    /// against kb: the reproduction of the paper, kept as the baseline.
    Paper,
    /// Several distinct peers, a hall-of-fame opponent sample, competitive fitness sharing and a champion
    /// picked without kb ([`CoevolutionConfig`]).
    Coevolution,
}

impl Method {
    /// A method named on the command line.
    pub fn parse(s: &str) -> Result<Method> {
        match s {
            "paper" => Ok(Method::Paper),
            "coevolution" => Ok(Method::Coevolution),
            _ => bail!("evolve.method = {s:?} is unknown: expected \"paper\" or \"coevolution\""),
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Method::Paper => "paper",
            Method::Coevolution => "coevolution",
        }
    }
}

/// How a candidate becomes the run's `champion.json` (`method = "coevolution"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ChampionRule {
    /// A sampled master tournament: candidates play reciprocal pairs against a fixed panel of the run's
    /// own generation champions; kb takes no part.
    Panel,
    /// The paper method's rule: games against kb in 07-maze (`evolve.champion_games`). kb then takes
    /// part in choosing the controller that is tested against it: results so picked are reported apart.
    Kb,
    /// No champion: `champion.json` is not written.
    None,
}

/// How a coevolution run makes its initial networks and its offspring.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Variation {
    /// Initial networks with no connection, built by `coevolution.initial_sector_mutations`
    /// sector-coherent mutations; each offspring is its parent plus one (`mutation.sector_sigma`), no
    /// other operator: smooth, mirror-symmetric networks without hidden neurons.
    Sector,
    /// The `[evolve]` initial networks and the `[mutation]` operators, as the paper method uses them.
    Mutation,
}

/// Which networks a coevolution run under `variation = "sector"` evolves (src/evolve/mirror.rs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NetworkKind {
    /// Readings and bias straight to the motors: no hidden neuron.
    Linear,
    /// Also mirrored pairs of hidden neurons, each fed by sector-coherent filters of the readings.
    Hidden,
    /// The hidden pairs with a self-connection each: a memory of what was seen.
    Recurrent,
}

impl NetworkKind {
    /// The name a config file gives it.
    pub fn name(self) -> &'static str {
        match self {
            NetworkKind::Linear => "linear",
            NetworkKind::Hidden => "hidden",
            NetworkKind::Recurrent => "recurrent",
        }
    }
}

/// The shapes of a coevolution run's generated training mazes (src/maze.rs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MazeShapes {
    /// 24 × 18 mazes of 2 × 2 rooms, like world 7 and its layouts.
    #[serde(rename = "world-7")]
    World7,
    /// Mazes 18–48 cells across and 14–32 down, rooms 2 to 5 cells wide, from dense mazes to open
    /// halls with pillars.
    Varied,
    /// Every other maze of each kind: world 7's first, then a varied one.
    Mixed,
}

impl MazeShapes {
    /// The name a config file gives it.
    pub fn name(self) -> &'static str {
        match self {
            MazeShapes::World7 => "world-7",
            MazeShapes::Varied => "varied",
            MazeShapes::Mixed => "mixed",
        }
    }

    /// Is generated maze `k` of a set one of varied shape?
    pub fn varied(self, k: u64) -> bool {
        match self {
            MazeShapes::World7 => false,
            MazeShapes::Varied => true,
            MazeShapes::Mixed => k % 2 == 1,
        }
    }
}

/// The options of `method = "coevolution"` (docs/COEVOLUTION.md). None of them is used by the paper
/// method. Each is a departure from the paper that docs/REPRODUCTION.md measures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CoevolutionConfig {
    /// Distinct peers of the population each individual meets per generation, one reciprocal pair each
    /// (rounds of a round-robin schedule over a seeded shuffle, so no peer repeats).
    pub peers: u32,
    /// Champions of earlier generations (the hall of fame) drawn each generation; every individual plays
    /// one reciprocal pair against each, on the same starts.
    pub hall_opponents: u32,
    /// Competitive fitness sharing (Rosin & Belew): each opponent's points are divided among the
    /// individuals that scored against it, so a win over an opponent few beat counts more.
    pub sharing: bool,
    /// Points added per won game for an early capture: `capture_bonus · (1 − step / max_steps)`.
    /// 0 is the paper's Table 1.
    pub capture_bonus: f64,
    /// m of mode 1 in coevolution runs, in place of `fitness.saturation_penalty` (the paper's m, which
    /// the paper method uses): 0 lets networks drive at full speed while they learn to move.
    pub saturation_penalty: f64,
    /// Points per game the individual did not win for coming near the opponent goal:
    /// `approach_bonus · max(0, 1 − approach / D)`, with `approach` the closest its robots came to the
    /// goal's centre and D the stage world's minimal competence distance. Added to either mode, never
    /// shared: a graded credit for exploring toward the goal in the draws. 0 is the paper's fitness.
    pub approach_bonus: f64,
    /// Mazes like world 7 generated for each generation of the last stage (src/maze.rs), each reciprocal
    /// pair drawing one, in place of `evolve.maze_layouts`; the champion panel then plays in eight
    /// generated mazes of its own. 0: the hand-drawn layouts.
    pub generated_mazes: u32,
    /// The shapes of the generated mazes (both the training ones and the panel's); without generated
    /// mazes it has no effect.
    pub maze_shapes: MazeShapes,
    /// How `champion.json` is chosen.
    pub champion: ChampionRule,
    /// Members of the champion panel: generation champions evenly spaced over the run, the last included.
    pub panel_size: u32,
    /// Reciprocal pairs each candidate plays against each panel member in the first round; the best
    /// `finalists` play four times as many more on other starts, and the best total is the champion.
    pub panel_pairs: u32,
    pub finalists: u32,
    /// Every this many generations the generation champion plays `progress_games` games against kb and as
    /// many against earlier champions, on fixed starts in 07-maze, for `generations.csv` only. 0: never.
    pub progress_every: u32,
    pub progress_games: u32,
    /// How initial networks and offspring are made.
    pub variation: Variation,
    /// Sector-coherent mutations that build each initial network under `variation = "sector"`.
    pub initial_sector_mutations: u32,
    /// The networks evolved under `variation = "sector"`.
    pub network: NetworkKind,
    /// Under a `network` with hidden neurons, the share of offspring whose mutation adds or changes a
    /// hidden pair (src/evolve/mirror.rs) instead of the direct sector-coherent one.
    pub hidden_rate: f64,
    /// Under `variation = "sector"`, the share of offspring whose one mutation changes the weights from
    /// the role input (src/net.rs `role_value`: −1 … 1 by rank within the team) to the motors or to a
    /// hidden pair (src/evolve/mirror.rs `perturb_role`), so that teammates can learn to behave
    /// differently. 0: no role input, as before.
    pub role_rate: f64,
}

impl Default for CoevolutionConfig {
    fn default() -> Self {
        CoevolutionConfig {
            peers: 2,
            hall_opponents: 1,
            sharing: true,
            capture_bonus: 1.0,
            saturation_penalty: 0.0,
            approach_bonus: 0.0,
            generated_mazes: 8,
            maze_shapes: MazeShapes::Mixed,
            champion: ChampionRule::Panel,
            panel_size: 8,
            panel_pairs: 2,
            finalists: 16,
            progress_every: 10,
            progress_games: 20,
            variation: Variation::Sector,
            initial_sector_mutations: 10,
            network: NetworkKind::Linear,
            hidden_rate: 0.25,
            role_rate: 0.0,
        }
    }
}

impl Default for EvolveConfig {
    fn default() -> Self {
        EvolveConfig {
            population: 100,
            generations: 200,
            mode: Mode::Incremental,
            seed: 1,
            graduation_fraction: 0.5,
            checkpoint_every: 10,
            initial_hidden_max: 4,
            initial_connections: 20,
            initial_wiring: Vec::new(),
            maze_layouts: 1,
            pairs_per_generation: 1,
            champion_games: 120,
            method: Method::Coevolution,
        }
    }
}
