//! Sweep files: the `[sweep]` table of axes over a base config, and their errors with the line.

use super::*;

/// The `[sweep]` table: the axes, each a list.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axes {
    #[serde(default = "default_seeds")]
    pub seeds: Seeds,
    #[serde(default = "default_modes")]
    pub modes: Vec<String>,
    #[serde(default = "default_populations")]
    pub populations: Vec<u32>,
    #[serde(default = "default_team_sizes")]
    pub team_sizes: Vec<u32>,
    /// Generations of every cell (default 100; `evolve.generations` is ignored in a sweep).
    #[serde(default = "default_generations")]
    pub generations: u32,
    /// Games of each cell's best against the knowledge-based controller (0: no tournament).
    #[serde(default = "default_tournament_games")]
    pub tournament_games: u32,
}

/// Seeds as a list or as an inclusive range "a..b".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Seeds {
    List(Vec<u64>),
    Range(String),
}

fn default_seeds() -> Seeds {
    Seeds::List(vec![1, 2])
}
fn default_modes() -> Vec<String> {
    vec!["incremental".into(), "all-in-one".into()]
}
fn default_populations() -> Vec<u32> {
    vec![40, 80]
}
fn default_team_sizes() -> Vec<u32> {
    vec![3]
}
fn default_generations() -> u32 {
    100
}
fn default_tournament_games() -> u32 {
    240
}

impl Default for Axes {
    fn default() -> Self {
        Axes {
            seeds: default_seeds(),
            modes: default_modes(),
            populations: default_populations(),
            team_sizes: default_team_sizes(),
            generations: default_generations(),
            tournament_games: default_tournament_games(),
        }
    }
}

/// Parse "1..8" (inclusive) or "1,2,5" into seeds.
pub fn parse_seeds(s: &str) -> Result<Vec<u64>> {
    let bad = || anyhow::anyhow!("seeds {s:?}: expected a list (1,2,5) or an inclusive range (1..8)");
    if let Some((a, b)) = s.split_once("..") {
        let (a, b): (u64, u64) = (a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?);
        if b < a || b - a >= 100_000 {
            bail!("seeds {s:?}: the range must run upwards and hold at most 100000 seeds");
        }
        return Ok((a..=b).collect());
    }
    s.split(',').map(|x| x.trim().parse().map_err(|_| bad())).collect()
}

impl Seeds {
    pub fn list(&self) -> Result<Vec<u64>> {
        match self {
            Seeds::List(v) => Ok(v.clone()),
            Seeds::Range(s) => parse_seeds(s),
        }
    }
}

/// A sweep file as written: the axes and the base config's tables.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    #[serde(default)]
    sweep: Axes,
    #[serde(default)]
    game: GameConfig,
    #[serde(default)]
    sense: SenseConfig,
    #[serde(default)]
    net: NetConfig,
    #[serde(default)]
    mutation: MutationConfig,
    #[serde(default)]
    fitness: FitnessConfig,
    #[serde(default)]
    evolve: EvolveConfig,
    #[serde(default)]
    coevolution: CoevolutionConfig,
}

/// The line (1-based) of the first line of `text` that assigns `key`, for error messages.
fn line_of(text: &str, key: &str) -> Option<usize> {
    text.lines()
        .position(|l| l.trim_start().strip_prefix(key).is_some_and(|r| r.trim_start().starts_with('=')))
        .map(|i| i + 1)
}

/// Load a sweep file: the axes and the base config. Errors name the file, the key and its line.
pub fn load(path: &Path) -> Result<(Axes, Config)> {
    let text = std::fs::read_to_string(path).with_context(|| format!("{}: cannot read sweep file", path.display()))?;
    let f: SweepFile =
        toml::from_str(&text).map_err(|e| anyhow::anyhow!("{}: {}", path.display(), e.to_string().trim_end()))?;
    let base = Config {
        game: f.game,
        sense: f.sense,
        net: f.net,
        mutation: f.mutation,
        fitness: f.fitness,
        evolve: f.evolve,
        coevolution: f.coevolution,
    };
    // checked here to name the file; each cell's config, the base with the cell's values, is checked again
    base.validated().with_context(|| format!("{}: invalid base config", path.display()))?;
    let sweep = Sweep { axes: f.sweep.clone(), base: base.clone() };
    if let Err(e) = sweep.cells() {
        // name the line of the axis the error is about
        let key = ["seeds", "modes", "populations", "team_sizes", "generations", "tournament_games"]
            .into_iter()
            .find(|k| format!("{e:#}").contains(&format!("sweep.{k}")));
        let at = key.and_then(|k| line_of(&text, k)).map(|l| format!(":{l}")).unwrap_or_default();
        bail!("{}{at}: {e:#}", path.display());
    }
    Ok((f.sweep, base))
}
