//! The CPU reference backend: each game is stepped to its end by one thread, games in parallel with
//! rayon, each step the reference step of [`crate::step`] on the widest SIMD path this machine has.

use super::Backend;
use crate::game::{Batch, RUNNING};
use crate::lanes::vector::I32s;
use crate::lanes::{self, LaneTables, LaneWork, SimdPath};
use crate::step::{split_games, step_game_lanes, GamePart, Shared};
use anyhow::Result;
use rayon::prelude::*;

/// One game played for at most `steps` steps, as lane work.
struct PlayGame<'s, 'a, 'g> {
    sh: &'s Shared<'a>,
    part: GamePart<'g>,
    steps: u32,
}

impl LaneWork for PlayGame<'_, '_, '_> {
    type Output = ();
    #[inline(always)]
    fn run<V: I32s>(self) {
        let (g, r, a) = self.part;
        let mut left = self.steps;
        while g.outcome == RUNNING && left > 0 {
            step_game_lanes::<V>(self.sh, g, r, a, None);
            left -= 1;
        }
    }
}

/// The reference backend. `threads: None` uses rayon's global pool (all cores).
pub struct CpuBackend {
    pool: Option<rayon::ThreadPool>,
    path: SimdPath,
}

impl CpuBackend {
    /// A backend on the SIMD path `CTF_SIMD` names, else the widest this machine has.
    pub fn new(threads: Option<usize>) -> Result<CpuBackend> {
        CpuBackend::with_path(threads, SimdPath::from_env()?)
    }

    /// A backend on a given SIMD path (an error if this machine lacks it).
    pub fn with_path(threads: Option<usize>, path: SimdPath) -> Result<CpuBackend> {
        if !path.available() {
            anyhow::bail!("SIMD path {path} is not available on this machine");
        }
        let pool = match threads {
            Some(0) => anyhow::bail!("--threads must be at least 1"),
            Some(n) => Some(rayon::ThreadPoolBuilder::new().num_threads(n).build()?),
            None => None,
        };
        Ok(CpuBackend { pool, path })
    }

    fn threads(&self) -> usize {
        self.pool.as_ref().map_or_else(rayon::current_num_threads, |p| p.current_num_threads())
    }
}

impl Backend for CpuBackend {
    fn name(&self) -> String {
        format!("cpu (rayon, {} threads, {})", self.threads(), self.path)
    }

    fn play_steps(&self, batch: &mut Batch, steps: u32) -> Result<()> {
        // built per call: microseconds a world
        let tables = (self.path != SimdPath::Scalar).then(|| LaneTables::of(batch));
        let (sh, parts) = split_games(batch, tables.as_ref());
        let run = || {
            parts.into_par_iter().for_each(|part| {
                lanes::dispatch(self.path, PlayGame { sh: &sh, part, steps });
            })
        };
        match &self.pool {
            Some(p) => p.install(run),
            None => run(),
        }
        Ok(())
    }
}
