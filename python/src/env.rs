//! `VecGames`: the stepping core of the environments (ctf_evo.vector, ctf_evo.parallel), writing
//! into arrays the caller allocated once; and `kb` on readings.

use crate::evaluator::outcome_dict;
use crate::{config_or_default, controller, err, game_count, whole, Config, World};
use ctf_evo::fixed::VAL_ONE;
use ctf_evo::lanes::SimdPath;
use ctf_evo::net::N_READINGS;
use ctf_evo::vecenv::{self, Events, Obs, Side};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArrayDyn, PyReadwriteArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `games` games of `world` stepped one step at a time; `red` and `green` are each "python" (driven:
/// readings out, wheel commands in) or an engine controller (a Genome or a name as for `Evaluator`).
/// Episode e of game i starts from `derive(seed, e·games + i)`. `autoreset`: an ended game begins
/// its next episode at the next `step` instead of moving (gymnasium's next-step mode). `simd`: the
/// CPU path ("scalar", "avx2", "avx512"; default: `CTF_SIMD`, else the widest), the same results on
/// every path and thread count. `shaping`: the weight of the default reward's approach term.
#[pyclass(module = "ctf_evo")]
pub struct VecGames {
    inner: vecenv::VecGames,
}

fn side(obj: &Bound<'_, PyAny>, cfg: &ctf_evo::config::ValidConfig) -> PyResult<Side> {
    if obj.extract::<String>().is_ok_and(|s| s == "python") {
        return Ok(Side::Driven);
    }
    Ok(Side::Engine(controller(obj, cfg)?))
}

fn contiguous<T>(r: Result<T, numpy::AsSliceError>, what: &str) -> PyResult<T> {
    r.map_err(|_| PyValueError::new_err(format!("{what} must be a C-contiguous array")))
}

#[pymethods]
impl VecGames {
    #[new]
    #[pyo3(signature = (world, red, green, games, *, seed=None, threads=None, config=None, autoreset=true, simd=None, shaping=0.0))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        world: &World,
        red: &Bound<'_, PyAny>,
        green: &Bound<'_, PyAny>,
        games: &Bound<'_, PyAny>,
        seed: Option<&Bound<'_, PyAny>>,
        threads: Option<usize>,
        config: Option<&Config>,
        autoreset: bool,
        simd: Option<&str>,
        shaping: f32,
    ) -> PyResult<VecGames> {
        let cfg = config_or_default(config);
        let games = game_count(games, "games", cfg.game.team_size, 0)?;
        // 0 unless given
        let seed = seed.map(|s| whole(s, "seed")).transpose()?.unwrap_or(0);
        let sides = [side(red, &cfg)?, side(green, &cfg)?];
        let path = match simd {
            Some(s) => SimdPath::parse(s),
            None => SimdPath::from_env(),
        }
        .map_err(err)?;
        let world = (*world.inner).clone();
        let inner = vecenv::VecGames::new(
            cfg,
            world,
            sides,
            games,
            vecenv::Options { seed, threads, path, autoreset, shaping },
        )
        .map_err(err)?;
        Ok(VecGames { inner })
    }

    #[getter]
    fn games(&self) -> usize {
        self.inner.games()
    }

    #[getter]
    fn team_size(&self) -> usize {
        self.inner.team_size()
    }

    /// Driven robots per game (red's first).
    #[getter]
    fn driven_robots(&self) -> usize {
        self.inner.driven_robots()
    }

    /// (red driven, green driven).
    #[getter]
    fn driven(&self) -> (bool, bool) {
        let d = self.inner.driven();
        (d[0], d[1])
    }

    #[getter]
    fn max_steps(&self) -> u32 {
        self.inner.config().game.max_steps
    }

    /// The episode each game is in, from 0.
    fn episodes<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u64>> {
        PyArray1::from_vec(py, self.inner.episodes().to_vec())
    }

    /// Every game's step count now.
    fn steps<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<u32>> {
        PyArray1::from_vec(py, self.inner.batch().games.iter().map(|g| g.step).collect())
    }

    /// Per game (rows), per team (red, green): the distance in units from the centre of the goal the
    /// team attacks to its nearest robot, now (float32, as `step` writes it).
    fn goal_dist<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let d: Vec<f32> = self.inner.goal_dist().into_iter().flatten().collect();
        PyArray1::from_vec(py, d).reshape([self.inner.games(), 2])
    }

    /// FNV-1a of the games' whole state (headers, robots, neuron values): equal hashes, equal states;
    /// 16 hexadecimal digits, as `ctf play --json` prints it.
    fn state_hash(&self) -> String {
        format!("{:016x}", self.inner.batch().state_hash())
    }

    /// Every game begun again as episode 0 from `seed`; the readings go to `obs` (float32 for
    /// [0, 1], int32 for raw Q12; shape games × driven robots × 150, C-contiguous).
    fn reset(&mut self, py: Python<'_>, seed: &Bound<'_, PyAny>, obs: &Bound<'_, PyAny>) -> PyResult<()> {
        let seed = whole(seed, "seed")?;
        with_obs(obs, |o| py.detach(|| self.inner.reset(seed, o)))
    }

    /// One step of every game with the driven robots' `actions` (float32, games × driven robots × 2,
    /// C-contiguous); the new readings to `obs`, and per game `outcome` (uint8), `terminated`,
    /// `truncated`, `restarted` (bool), `goal_dist` and `reward` (float32, games × 2: red, green; the
    /// default reward with this object's `shaping`). Nothing is allocated.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArrayDyn<'_, f32>,
        obs: &Bound<'_, PyAny>,
        mut outcome: PyReadwriteArrayDyn<'_, u8>,
        mut terminated: PyReadwriteArrayDyn<'_, bool>,
        mut truncated: PyReadwriteArrayDyn<'_, bool>,
        mut restarted: PyReadwriteArrayDyn<'_, bool>,
        mut goal_dist: PyReadwriteArrayDyn<'_, f32>,
        mut reward: PyReadwriteArrayDyn<'_, f32>,
    ) -> PyResult<()> {
        let a = contiguous(actions.as_slice(), "actions")?;
        let ev = events(&mut outcome, &mut terminated, &mut truncated, &mut restarted, &mut goal_dist, &mut reward)?;
        with_obs(obs, |o| py.detach(|| self.inner.step(a, o, ev)))
    }

    /// Every game's record now, as `Evaluator.play`'s arrays without `state_hash` and `backend` (for a
    /// game that ended: its result).
    fn results<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let outcomes = self.inner.batch().outcomes();
        outcome_dict(py, &outcomes, &|t| self.inner.mode1(t))
    }

    /// Step `steps` times inside the engine, cycling through `actions` (k × games × driven robots ×
    /// 2), into the same arrays as `step`, with the GIL released throughout: the engine's own speed
    /// for the same work, for comparing with a Python loop.
    #[allow(clippy::too_many_arguments)]
    fn run_steps(
        &mut self,
        py: Python<'_>,
        steps: usize,
        actions: PyReadonlyArrayDyn<'_, f32>,
        obs: &Bound<'_, PyAny>,
        mut outcome: PyReadwriteArrayDyn<'_, u8>,
        mut terminated: PyReadwriteArrayDyn<'_, bool>,
        mut truncated: PyReadwriteArrayDyn<'_, bool>,
        mut restarted: PyReadwriteArrayDyn<'_, bool>,
        mut goal_dist: PyReadwriteArrayDyn<'_, f32>,
        mut reward: PyReadwriteArrayDyn<'_, f32>,
    ) -> PyResult<()> {
        let a = contiguous(actions.as_slice(), "actions")?;
        let per = self.inner.games() * self.inner.driven_robots() * 2;
        if per == 0 || a.is_empty() || a.len() % per != 0 {
            return Err(PyValueError::new_err(format!("actions: {} values, not a multiple of {per}", a.len())));
        }
        let mut ev =
            events(&mut outcome, &mut terminated, &mut truncated, &mut restarted, &mut goal_dist, &mut reward)?;
        let inner = &mut self.inner;
        with_obs(obs, |mut o| {
            py.detach(|| {
                for chunk in a.chunks(per).cycle().take(steps) {
                    inner.step(chunk, o.reborrow(), ev.reborrow())?;
                }
                Ok(())
            })
        })
    }
}

/// A step's output arrays as the engine's [`Events`] (each C-contiguous, else an error naming it).
fn events<'a>(
    outcome: &'a mut PyReadwriteArrayDyn<'_, u8>,
    terminated: &'a mut PyReadwriteArrayDyn<'_, bool>,
    truncated: &'a mut PyReadwriteArrayDyn<'_, bool>,
    restarted: &'a mut PyReadwriteArrayDyn<'_, bool>,
    goal_dist: &'a mut PyReadwriteArrayDyn<'_, f32>,
    reward: &'a mut PyReadwriteArrayDyn<'_, f32>,
) -> PyResult<Events<'a>> {
    Ok(Events {
        outcome: contiguous(outcome.as_slice_mut(), "outcome")?,
        terminated: contiguous(terminated.as_slice_mut(), "terminated")?,
        truncated: contiguous(truncated.as_slice_mut(), "truncated")?,
        restarted: contiguous(restarted.as_slice_mut(), "restarted")?,
        goal_dist: contiguous(goal_dist.as_slice_mut(), "goal_dist")?,
        reward: contiguous(reward.as_slice_mut(), "reward")?,
    })
}

/// `f` with the observation buffer `obs` (float32 or int32) as a slice.
fn with_obs<R>(obs: &Bound<'_, PyAny>, f: impl FnOnce(Obs) -> anyhow::Result<R>) -> PyResult<R> {
    if let Ok(mut a) = obs.extract::<PyReadwriteArrayDyn<'_, f32>>() {
        return f(Obs::Unit(contiguous(a.as_slice_mut(), "obs")?)).map_err(err);
    }
    if let Ok(mut a) = obs.extract::<PyReadwriteArrayDyn<'_, i32>>() {
        return f(Obs::Q12(contiguous(a.as_slice_mut(), "obs")?)).map_err(err);
    }
    Err(PyValueError::new_err("obs must be a writeable float32 or int32 NumPy array"))
}

/// kb's commands for readings whose last axis is 150 (float in [0, 1], or int Q12).
pub fn kb_commands<'py>(py: Python<'py>, readings: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let (q, shape): (Vec<i32>, Vec<usize>) = if let Ok(a) = readings.extract::<PyReadonlyArrayDyn<'_, f32>>() {
        let v = a.as_array();
        if v.iter().any(|x| x.is_nan()) {
            return Err(PyValueError::new_err("readings: NaN"));
        }
        (v.iter().map(|&x| (x * VAL_ONE as f32).round() as i32).collect(), a.shape().to_vec())
    } else if let Ok(a) = readings.extract::<PyReadonlyArrayDyn<'_, i32>>() {
        (a.as_array().iter().copied().collect(), a.shape().to_vec())
    } else {
        return Err(PyValueError::new_err("readings must be a float32 or int32 NumPy array"));
    };
    if shape.last() != Some(&N_READINGS) {
        return Err(PyValueError::new_err(format!(
            "readings: the last axis must be {N_READINGS}, got shape {shape:?}"
        )));
    }
    if let Some(v) = q.iter().find(|&&v| !(0..=VAL_ONE).contains(&v)) {
        return Err(PyValueError::new_err(format!("readings: {v} / 4096 is outside [0, 1]")));
    }
    let out: Vec<f32> = q
        .chunks(N_READINGS)
        .flat_map(|r| {
            let (l, r) = ctf_evo::control::kb(r);
            [l as f32 / VAL_ONE as f32, r as f32 / VAL_ONE as f32]
        })
        .collect();
    let mut dims = shape[..shape.len() - 1].to_vec();
    dims.push(2);
    Ok(PyArray1::from_vec(py, out).reshape(dims)?.into_any())
}
