//! `Evaluator`: batches of whole games played on a backend, results as NumPy arrays.

use crate::{config_or_default, controller, err, game_count, whole, Config, World};
use ctf_evo::backend::{self, Backend};
use ctf_evo::config::ValidConfig;
use ctf_evo::evolve::fitness;
use ctf_evo::game::Outcome;
use ctf_evo::game::{Batch, Controller, GameSpec};
use ctf_evo::result::TeamRecord;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// Plays batches of games to their end on one backend: "cpu", "gpu" (any adapter, lavapipe too) or
/// "auto" (a hardware GPU if there is one, else the CPU); `backend_name` says which. The GIL is
/// released while the games are built and played.
#[pyclass(frozen, module = "ctf_evo")]
pub struct Evaluator {
    backend: Box<dyn Backend>,
    cfg: ValidConfig,
}

/// One side's controllers: one for every game, or a list with one per game.
fn controllers(obj: &Bound<'_, PyAny>, games: usize, cfg: &ValidConfig, side: &str) -> PyResult<Vec<Controller>> {
    if let Ok(list) = obj.cast::<PyList>() {
        if list.len() != games {
            return Err(PyValueError::new_err(format!("{side}: {} controllers for {games} games", list.len())));
        }
        return list.iter().map(|c| controller(&c, cfg)).collect();
    }
    Ok(vec![controller(obj, cfg)?; games])
}

#[pymethods]
impl Evaluator {
    #[new]
    #[pyo3(signature = (backend="cpu", *, threads=None, config=None))]
    fn new(py: Python<'_>, backend: &str, threads: Option<usize>, config: Option<&Config>) -> PyResult<Evaluator> {
        let cfg = config_or_default(config);
        let name = backend.to_string();
        let backend = py.detach(|| backend::select(&name, threads)).map_err(err)?;
        Ok(Evaluator { backend, cfg })
    }

    /// What plays the games, e.g. "cpu (rayon, 2 threads, avx2)" or the GPU adapter's name.
    #[getter]
    fn backend_name(&self) -> String {
        self.backend.name()
    }

    #[getter]
    fn config(&self) -> Config {
        Config { inner: self.cfg.clone() }
    }

    /// Play games of `world` between `red` and `green` (each a controller, or a list of one per
    /// game) from the start seeds `seeds` (uint64), or, without them, from `ctf play --seed SEED
    /// --games GAMES`'s seeds. Returns a dict of arrays, one row per game: `outcome` (uint8: 1 red
    /// won, 2 green won, 3 draw), `capture_step` (0 for none), `steps`, and per team (columns red,
    /// green) `distance` (the best robot's largest distance from its start, units), `approach`
    /// (nearest to the opponent goal's centre, units), `stuck`, `saturated`, and `mode1` (mode 1 of
    /// the bimodal fitness, `F_dist − s·[stuck] − m·[saturated]`, in [−α_d − s − m, 0]); with
    /// `state_hash` (16 hexadecimal digits: `ctf play --json`'s for the same games) and `backend`.
    #[pyo3(signature = (world, red, green, *, seeds=None, seed=None, games=None))]
    #[allow(clippy::too_many_arguments)]
    fn play<'py>(
        &self,
        py: Python<'py>,
        world: &World,
        red: &Bound<'py, PyAny>,
        green: &Bound<'py, PyAny>,
        seeds: Option<PyReadonlyArray1<'py, u64>>,
        seed: Option<&Bound<'py, PyAny>>,
        games: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        // 1 unless given, as `ctf play`
        let seed = seed.map(|s| whole(s, "seed")).transpose()?.unwrap_or(1);
        let games = games.map(|g| game_count(g, "games", self.cfg.game.team_size, 0)).transpose()?;
        let seeds: Vec<u64> = match (seeds, games) {
            (Some(s), None) => s.as_array().to_vec(),
            (None, Some(n)) => (0..n as u64).map(|i| ctf_evo::rng::derive(seed, i)).collect(),
            (None, None) => return Err(PyValueError::new_err("give seeds (an array) or games (a count)")),
            (Some(_), Some(_)) => return Err(PyValueError::new_err("give seeds or games, not both")),
        };
        if seeds.is_empty() {
            return Err(PyValueError::new_err("no games to play"));
        }
        let n = seeds.len();
        let (reds, greens) = (controllers(red, n, &self.cfg, "red")?, controllers(green, n, &self.cfg, "green")?);
        let specs: Vec<GameSpec> = seeds
            .iter()
            .zip(reds.into_iter().zip(greens))
            .map(|(&start_seed, (red, green))| GameSpec { world: 0, start_seed, red, green })
            .collect();
        let w = world.inner.clone();
        let (backend, cfg) = (self.backend.as_ref(), &self.cfg);
        let (outcomes, hash) = py
            .detach(|| -> anyhow::Result<(Vec<Outcome>, u64)> {
                let mut batch = Batch::new(cfg, std::slice::from_ref(&*w), &specs)?;
                backend.play(&mut batch)?;
                Ok((batch.outcomes(), batch.state_hash()))
            })
            .map_err(err)?;
        let mode1 = |t: &TeamRecord| fitness::mode1_game(t, w.min_competence_distance(), &cfg.fitness);
        let d = outcome_dict(py, &outcomes, &mode1)?;
        d.set_item("state_hash", format!("{hash:016x}"))?;
        d.set_item("backend", self.backend.name())?;
        Ok(d)
    }
}

/// The per-game arrays of [`Evaluator::play`] (and of the environments' games), with `mode1(team)`.
pub(crate) fn outcome_dict<'py>(
    py: Python<'py>,
    outcomes: &[Outcome],
    mode1: &dyn Fn(&TeamRecord) -> f64,
) -> PyResult<Bound<'py, PyDict>> {
    let n = outcomes.len();
    let d = PyDict::new(py);
    let col = |f: &dyn Fn(&Outcome) -> u32| PyArray1::from_vec(py, outcomes.iter().map(f).collect());
    d.set_item("outcome", PyArray1::from_vec(py, outcomes.iter().map(|o| o.outcome as u8).collect()))?;
    d.set_item("capture_step", col(&|o| o.capture_step))?;
    d.set_item("steps", col(&|o| o.step))?;
    let teams: Vec<_> = outcomes.iter().flat_map(|o| [o.team(0), o.team(1)]).collect();
    let pair_f = |f: &dyn Fn(&TeamRecord) -> f64| PyArray1::from_vec(py, teams.iter().map(f).collect()).reshape([n, 2]);
    let pair_b =
        |f: &dyn Fn(&TeamRecord) -> bool| PyArray1::from_vec(py, teams.iter().map(f).collect()).reshape([n, 2]);
    d.set_item("distance", pair_f(&|t| t.distance)?)?;
    d.set_item("approach", pair_f(&|t| t.approach)?)?;
    d.set_item("stuck", pair_b(&|t| t.stuck)?)?;
    d.set_item("saturated", pair_b(&|t| t.saturated)?)?;
    d.set_item("mode1", pair_f(mode1)?)?;
    Ok(d)
}
