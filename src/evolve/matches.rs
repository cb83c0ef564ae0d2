//! Reciprocal pairs between controllers outside the evolving population (the champion panel, the
//! progress columns, `ctf ciao`, `ctf master`), played in batches on the backend.

use crate::backend::Backend;
use crate::config::ValidConfig;
use crate::game::{Batch, Controller, GameSpec};
use crate::result::Winner;
use crate::world::World;
use anyhow::Result;

/// At most this many games per batch (a match is never split).
pub const MATCH_BATCH_GAMES: usize = 65_536;

/// One reciprocal pair: `a` red and `b` green, then the colours swapped, on one start in one world.
#[derive(Debug, Clone)]
pub struct Match {
    pub a: Controller,
    pub b: Controller,
    /// Index into the worlds passed to [`play`].
    pub world: usize,
    pub start_seed: u64,
}

/// `a`'s wins, losses and draws in a match (0 to 2 each, summing to 2).
pub type Wld = [u32; 3];

/// Play every match; per match `a`'s record.
pub fn play(cfg: &ValidConfig, worlds: &[World], matches: &[Match], backend: &dyn Backend) -> Result<Vec<Wld>> {
    let mut out = Vec::with_capacity(matches.len());
    for chunk in matches.chunks(MATCH_BATCH_GAMES / 2) {
        let specs: Vec<GameSpec> = chunk
            .iter()
            .flat_map(|m| {
                [
                    GameSpec { world: m.world, start_seed: m.start_seed, red: m.a.clone(), green: m.b.clone() },
                    GameSpec { world: m.world, start_seed: m.start_seed, red: m.b.clone(), green: m.a.clone() },
                ]
            })
            .collect();
        let outcomes = backend.play_outcomes(Batch::new(cfg, worlds, &specs)?)?;
        for pair in outcomes.chunks(2) {
            let mut r = [0u32; 3];
            for (o, a_wins) in [(&pair[0], Winner::Red), (&pair[1], Winner::Green)] {
                match o.winner() {
                    Winner::Draw => r[2] += 1,
                    w if w == a_wins => r[0] += 1,
                    _ => r[1] += 1,
                }
            }
            out.push(r);
        }
    }
    Ok(out)
}

/// The sum of records.
pub fn total<'a>(records: impl IntoIterator<Item = &'a Wld>) -> Wld {
    records.into_iter().fold([0; 3], |t, r| [t[0] + r[0], t[1] + r[1], t[2] + r[2]])
}
