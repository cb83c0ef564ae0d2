//! How a run's champions compare across generations, from its hall of fame: Cliff & Miller's CIAO
//! matrix (current individual against ancestral opponents) and Floreano & Nolfi's master tournament
//! (each generation's champion against all the run's champions). Both play reciprocal pairs in the
//! run's last-stage world on fixed starts of their own, all games in batches on the backend.

use super::hall::HallEntry;
use super::matches::{self, Match, Wld};
use crate::backend::Backend;
use crate::config::ValidConfig;
use crate::game::Controller;
use crate::rng::derive;
use crate::world::World;
use anyhow::Result;

/// Seeds of the starts. Pair p between the champions of generations a and b starts from
/// [`start_seed`]: every cell has starts of its own (a few starts shared by all cells would measure
/// only those starts), and a against b plays the same games as b against a.
pub const CIAO_SEED: u64 = 0x4349414f;
pub const MASTER_SEED: u64 = 0x4d415354;

/// The start of pair `p` between the champions of generations `a` and `b` (symmetric in a and b).
pub fn start_seed(seed: u64, a: u32, b: u32, p: usize) -> u64 {
    let (lo, hi) = (a.min(b) as u64, a.max(b) as u64);
    derive(derive(seed, lo << 32 | hi), p as u64)
}

/// A record's score in [−1, 1]: (wins − losses) / games.
pub fn score(r: &Wld) -> f64 {
    let n = r.iter().sum::<u32>();
    if n == 0 {
        0.0
    } else {
        (r[0] as f64 - r[1] as f64) / n as f64
    }
}

/// How many reciprocal pairs each cell of a matrix plays, and the seed of their starts.
#[derive(Debug, Clone, Copy)]
pub struct Cells {
    pub pairs: usize,
    pub seed: u64,
}

/// Every entry of `rows` against every entry of `cols`, `cells.pairs` reciprocal pairs each; `m[i][j]`
/// is row i's record against column j. `progress` is called with the share done after each batch.
pub fn matrix(
    cfg: &ValidConfig,
    world: &World,
    rows: &[&HallEntry],
    cols: &[&HallEntry],
    cells: Cells,
    backend: &dyn Backend,
    progress: &dyn Fn(f64),
) -> Result<Vec<Vec<Wld>>> {
    let Cells { pairs, seed } = cells;
    let mut ms = Vec::with_capacity(rows.len() * cols.len() * pairs);
    for r in rows {
        for c in cols {
            for p in 0..pairs {
                ms.push(Match {
                    a: Controller::Net(r.genome.clone()),
                    b: Controller::Net(c.genome.clone()),
                    world: 0,
                    start_seed: start_seed(seed, r.generation, c.generation, p),
                });
            }
        }
    }
    let mut recs = Vec::with_capacity(ms.len());
    // about twenty batches, for the progress bar (a game's result does not depend on its batch)
    let chunk = ms.len().div_ceil(20).max(1);
    for part in ms.chunks(chunk) {
        recs.extend(matches::play(cfg, std::slice::from_ref(world), part, backend)?);
        progress(recs.len() as f64 / ms.len() as f64);
    }
    Ok(recs.chunks(cols.len() * pairs).map(|row| row.chunks(pairs).map(matches::total).collect()).collect())
}

/// The entries of generations `every`, `2·every`, …, and the last.
pub fn every(hall: &[HallEntry], every: usize) -> Vec<&HallEntry> {
    let mut v: Vec<&HallEntry> = hall.iter().filter(|h| (h.generation as usize).is_multiple_of(every.max(1))).collect();
    if let Some(last) = hall.last() {
        if v.last().is_none_or(|h| h.generation != last.generation) {
            v.push(last);
        }
    }
    v
}
