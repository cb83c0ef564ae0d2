//! The Python module `ctf_evo._ctf_evo`: worlds, genomes, configs, the batched evaluator and the
//! stepping core of the environments, over the ctf-evo crate. The Python package (python/ctf_evo/)
//! wraps it in gymnasium's and PettingZoo's conventions. Every error of the engine becomes a
//! `ValueError` with the engine's message (which names the file where there is one).

mod env;
mod evaluator;

use ctf_evo::config::{Config as CoreConfig, ValidConfig};
use ctf_evo::game::Controller;
use ctf_evo::net::{self, Connection, Genome as CoreGenome};
use ctf_evo::{fixed::VAL_ONE, player, world};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

/// A genome's (sources, targets, weights).
type GenomeArrays<'py> = (Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<f64>>);

/// The engine's error as a Python `ValueError`, its causes joined with ": ".
pub(crate) fn err(e: anyhow::Error) -> PyErr {
    if e.downcast_ref::<ctf_evo::memory::TooLarge>().is_some() {
        return pyo3::exceptions::PyMemoryError::new_err(format!("{e:#}"));
    }
    PyValueError::new_err(format!("{e:#}"))
}

/// A whole number in 0..=u64::MAX (a seed, a count) from any Python int: a negative or oversized one
/// is a ValueError naming the argument `what` (PyO3's own conversion would raise OverflowError).
pub(crate) fn whole(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<u64> {
    let too_small = obj.lt(0).map_err(|_| pyo3::exceptions::PyTypeError::new_err(format!("{what} must be an int")))?;
    if too_small || obj.gt(u64::MAX)? {
        return Err(PyValueError::new_err(format!("{what} must be a whole number from 0 to {}, not {obj}", u64::MAX)));
    }
    obj.extract::<u64>()
        .map_err(|_| pyo3::exceptions::PyTypeError::new_err(format!("{what} must be an int, not {obj}")))
}

/// [`whole`] for a count of games: refused with MemoryError where they would not fit the machine
/// (`state`: neuron values a robot keeps across both sides).
pub(crate) fn game_count(obj: &Bound<'_, PyAny>, what: &str, team_size: u32, state: usize) -> PyResult<usize> {
    let n = whole(obj, what)?;
    ctf_evo::memory::ensure_games_fit(n as u128, team_size, state, &format!("{what} = {n}"))
        .map_err(|e| pyo3::exceptions::PyMemoryError::new_err(e.to_string()))?;
    Ok(n as usize)
}

/// A maze world: a file, or a built-in world by name or number ("07", "eval-maze").
#[pyclass(frozen, module = "ctf_evo")]
pub struct World {
    pub(crate) inner: Arc<world::World>,
}

#[pymethods]
impl World {
    #[new]
    fn new(name_or_path: PathBuf) -> PyResult<World> {
        let arg = name_or_path.to_string_lossy();
        Ok(World { inner: Arc::new(world::resolve(&arg).map_err(err)?) })
    }

    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    #[getter]
    fn width(&self) -> usize {
        self.inner.width
    }

    #[getter]
    fn height(&self) -> usize {
        self.inner.height
    }

    /// The world in its text format.
    fn to_text(&self) -> String {
        self.inner.to_text()
    }

    fn __repr__(&self) -> String {
        format!("World({:?}, {} x {})", self.inner.name, self.inner.width, self.inner.height)
    }
}

/// The game and network parameters: the defaults, or a TOML file as `ctf --config` reads it, with
/// `team_size` and `max_steps` overridden when given.
#[pyclass(frozen, module = "ctf_evo")]
#[derive(Clone)]
pub struct Config {
    pub(crate) inner: ValidConfig,
}

#[pymethods]
impl Config {
    #[new]
    #[pyo3(signature = (path=None, *, team_size=None, max_steps=None))]
    fn new(path: Option<PathBuf>, team_size: Option<u32>, max_steps: Option<u32>) -> PyResult<Config> {
        let cfg = match &path {
            Some(p) => CoreConfig::read(p).map_err(err)?,
            None => CoreConfig::default(),
        };
        let what = path.map_or("invalid parameters".to_string(), |p| format!("{}: invalid config", p.display()));
        with_values(cfg, team_size, max_steps, what)
    }

    /// This config with `team_size` and `max_steps` replaced where given.
    #[pyo3(signature = (*, team_size=None, max_steps=None))]
    fn replace(&self, team_size: Option<u32>, max_steps: Option<u32>) -> PyResult<Config> {
        with_values(self.inner.clone().into_inner(), team_size, max_steps, "invalid parameters".into())
    }

    #[getter]
    fn team_size(&self) -> u32 {
        self.inner.game.team_size
    }

    #[getter]
    fn max_steps(&self) -> u32 {
        self.inner.game.max_steps
    }

    /// The whole config as TOML (what `ctf` records in a run's config.toml).
    fn to_toml(&self) -> PyResult<String> {
        toml_text(&self.inner)
    }
}

/// `cfg` with the values given replaced, checked; an error says `what` and the key.
fn with_values(mut cfg: CoreConfig, team_size: Option<u32>, max_steps: Option<u32>, what: String) -> PyResult<Config> {
    if let Some(k) = team_size {
        cfg.game.team_size = k;
    }
    if let Some(m) = max_steps {
        cfg.game.max_steps = m;
    }
    Ok(Config { inner: cfg.validated().map_err(|e| err(e.context(what)))? })
}

fn toml_text(cfg: &ValidConfig) -> PyResult<String> {
    toml::to_string(cfg).map_err(|e| PyValueError::new_err(e.to_string()))
}

pub(crate) fn config_or_default(c: Option<&Config>) -> ValidConfig {
    c.map_or_else(ValidConfig::default, |c| c.inner.clone())
}

/// A network genome: 151 inputs (nodes 0–149 the readings, 150 the bias), `hidden` hidden neurons
/// (nodes 151 …), then the two motor outputs (left, right), and after them the role input (node
/// `role`, a source only: −1 … 1 by the robot's rank in its team). Weights are held in Q12 (multiples
/// of 1/4096, |w| <= 8): what is built or loaded is rounded to that grid, exactly what the engine runs.
#[pyclass(frozen, module = "ctf_evo")]
pub struct Genome {
    pub(crate) inner: Arc<CoreGenome>,
}

#[pymethods]
impl Genome {
    /// A genome file (`ctf`'s JSON format), checked against the config's network caps.
    #[staticmethod]
    #[pyo3(signature = (path, config=None))]
    fn load(path: PathBuf, config: Option<&Config>) -> PyResult<Genome> {
        let caps = config_or_default(config).net.clone();
        Ok(Genome { inner: Arc::new(CoreGenome::load(&path, &caps).map_err(err)?) })
    }

    /// A genome from its JSON text.
    #[staticmethod]
    #[pyo3(signature = (text, config=None))]
    fn from_json(text: &str, config: Option<&Config>) -> PyResult<Genome> {
        let caps = config_or_default(config).net.clone();
        let g = CoreGenome::from_json(text, &caps).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Genome { inner: Arc::new(g) })
    }

    /// A genome from arrays of equal length: connection i goes from node `sources[i]` to node
    /// `targets[i]` (a hidden or output neuron) with weight `weights[i]` (rounded to Q12).
    #[staticmethod]
    #[pyo3(signature = (hidden, sources, targets, weights, config=None))]
    fn from_arrays(
        hidden: usize,
        sources: PyReadonlyArray1<'_, i64>,
        targets: PyReadonlyArray1<'_, i64>,
        weights: PyReadonlyArray1<'_, f64>,
        config: Option<&Config>,
    ) -> PyResult<Genome> {
        let (s, t, w) = (sources.as_array(), targets.as_array(), weights.as_array());
        if s.len() != t.len() || s.len() != w.len() {
            return Err(PyValueError::new_err(format!(
                "sources, targets and weights must have one length (got {}, {}, {})",
                s.len(),
                t.len(),
                w.len()
            )));
        }
        let mut connections = Vec::with_capacity(s.len());
        for i in 0..s.len() {
            let node = |v: i64, what: &str| {
                u32::try_from(v)
                    .map_err(|_| PyValueError::new_err(format!("connection {i}: {what} node {v} is negative")))
            };
            if !w[i].is_finite() || w[i].abs() > net::MAX_WEIGHT {
                return Err(PyValueError::new_err(format!(
                    "connection {i}: weight {} is outside [-{}, {}]",
                    w[i],
                    net::MAX_WEIGHT,
                    net::MAX_WEIGHT
                )));
            }
            let weight = (w[i] * VAL_ONE as f64).round() as i32;
            connections.push(Connection { from: node(s[i], "source")?, to: node(t[i], "target")?, weight });
        }
        let g = CoreGenome { hidden, connections };
        g.validate(&config_or_default(config).net).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Genome { inner: Arc::new(g) })
    }

    /// The random network `ctf play --red random:SEED` plays.
    #[staticmethod]
    fn random(seed: &Bound<'_, PyAny>) -> PyResult<Genome> {
        Ok(Genome { inner: Arc::new(CoreGenome::random_default(whole(seed, "seed")?)) })
    }

    #[getter]
    fn hidden(&self) -> usize {
        self.inner.hidden
    }

    /// The role input's node (151 + hidden + 2): its value is −1 for a team's first robot, +1 for its
    /// last, evenly spaced between (0 for a robot alone), so one network can drive teammates differently.
    #[getter]
    fn role(&self) -> u32 {
        self.inner.role()
    }

    /// (sources, targets, weights) as NumPy arrays; the weights exactly as the engine holds them.
    fn arrays<'py>(&self, py: Python<'py>) -> GenomeArrays<'py> {
        let c = &self.inner.connections;
        (
            PyArray1::from_vec(py, c.iter().map(|c| c.from as i64).collect()),
            PyArray1::from_vec(py, c.iter().map(|c| c.to as i64).collect()),
            PyArray1::from_vec(py, c.iter().map(|c| c.weight as f64 / VAL_ONE as f64).collect()),
        )
    }

    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// Write the genome file (atomically: a crash leaves the old file or the new one).
    fn save(&self, path: PathBuf) -> PyResult<()> {
        self.inner.save(&path).map_err(err)
    }

    fn __len__(&self) -> usize {
        self.inner.connections.len()
    }

    fn __repr__(&self) -> String {
        format!("Genome(hidden={}, connections={})", self.inner.hidden, self.inner.connections.len())
    }
}

/// A side's controller from Python: a `Genome`, or a name `ctf` takes ("kb", "idle", "oracle", "random:SEED",
/// a genome file, "RUN/hall.jsonl@GENERATION").
pub(crate) fn controller(obj: &Bound<'_, PyAny>, cfg: &ValidConfig) -> PyResult<Controller> {
    if let Ok(g) = obj.cast::<Genome>() {
        return Ok(Controller::Net(g.get().inner.clone()));
    }
    if let Ok(s) = obj.extract::<PathBuf>() {
        return player::parse(&s.to_string_lossy(), &cfg.net).map_err(err);
    }
    Err(PyValueError::new_err(format!(
        "a controller is a Genome or a name (kb, idle, oracle, random:SEED, a genome file), not {}",
        obj.get_type().name()?
    )))
}

/// The start seeds `ctf play --seed SEED --games N` gives its games: `derive(seed, i)`.
#[pyfunction]
fn start_seeds<'py>(
    py: Python<'py>,
    seed: &Bound<'py, PyAny>,
    games: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<u64>>> {
    let seed = whole(seed, "seed")?;
    let games = whole(games, "games")?;
    ctf_evo::memory::ensure_fits(8 * games as u128, &format!("games = {games}"))
        .map_err(|e| pyo3::exceptions::PyMemoryError::new_err(e.to_string()))?;
    Ok(PyArray1::from_vec(py, (0..games).map(|i| ctf_evo::rng::derive(seed, i)).collect()))
}

/// kb's wheel commands for readings (any shape ending in 150; float readings in [0, 1] or raw Q12
/// integers): float32, the last axis 2 (left, right), exactly what the engine's kb commands.
#[pyfunction]
fn kb<'py>(py: Python<'py>, readings: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    env::kb_commands(py, readings)
}

#[pymodule]
fn _ctf_evo(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<World>()?;
    m.add_class::<Config>()?;
    m.add_class::<Genome>()?;
    m.add_class::<evaluator::Evaluator>()?;
    m.add_class::<env::VecGames>()?;
    m.add_function(wrap_pyfunction!(start_seeds, m)?)?;
    m.add_function(wrap_pyfunction!(kb, m)?)?;
    m.add("N_READINGS", net::N_READINGS)?;
    m.add("Q_ONE", VAL_ONE)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
