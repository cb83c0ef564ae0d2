//! The hall of fame: each generation's champion (its fittest individual), kept for the whole run.
//!
//! Coevolution draws opponents from it, the champion panel and the progress columns are made of it, and
//! `ctf ciao` and `ctf master` read it back from the run directory's `hall.jsonl`: one line per
//! generation, `{"generation": g, "world": "07-maze", "fitness": f, "genome": {…}}`, in order. A hall
//! entry is played later as the controller `RUN_DIR/hall.jsonl@G` (generation G's champion).

use crate::config::NetConfig;
use crate::net::Genome;
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Generation `generation`'s champion.
#[derive(Debug, Clone, PartialEq)]
pub struct HallEntry {
    /// 1-based, as in `generations.csv`.
    pub generation: u32,
    /// The world the generation played in.
    pub world: String,
    pub fitness: f64,
    pub genome: Arc<Genome>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct EntryFile {
    pub generation: u32,
    pub world: String,
    pub fitness: f64,
    pub genome: serde_json::Value,
}

impl HallEntry {
    pub(crate) fn to_file(&self) -> EntryFile {
        EntryFile {
            generation: self.generation,
            world: self.world.clone(),
            fitness: self.fitness,
            genome: self.genome.to_value(),
        }
    }

    pub(crate) fn from_file(f: EntryFile, caps: &NetConfig) -> Result<HallEntry> {
        if !f.fitness.is_finite() {
            bail!("generation {}: fitness {} is not a number", f.generation, f.fitness);
        }
        let genome = Genome::from_value(f.genome, caps).with_context(|| format!("generation {}", f.generation))?;
        Ok(HallEntry { generation: f.generation, world: f.world, fitness: f.fitness, genome: Arc::new(genome) })
    }
}

/// Check that a hall holds consecutive generations ending at `last` (a run resumed from a checkpoint
/// of the first version has no entries for the generations before it).
pub(crate) fn check_order(hall: &[HallEntry], last: Option<u32>) -> Result<()> {
    let Some(first) = hall.first().map(|h| h.generation) else { return Ok(()) };
    if let Some((i, h)) = hall.iter().enumerate().find(|(i, h)| h.generation as u64 != first as u64 + *i as u64) {
        bail!("entry {} is generation {}, expected {}", i + 1, h.generation, first as u64 + i as u64);
    }
    match last {
        Some(g) if hall.last().map(|h| h.generation) != Some(g) => bail!("the last entry is not generation {g}"),
        _ if first == 0 => bail!("generation 0 has no champion"),
        _ => Ok(()),
    }
}

/// `hall.jsonl`'s text.
pub fn to_jsonl(hall: &[HallEntry]) -> String {
    hall.iter().map(|h| serde_json::to_string(&h.to_file()).expect("hall entries serialise") + "\n").collect()
}

/// Parse a `hall.jsonl` named `name` (for messages); every line is checked (a genome within `caps`,
/// generations 1, 2, … in order). src/rundir.rs reads the file.
pub fn parse(text: &str, name: &str, caps: &NetConfig) -> Result<Vec<HallEntry>> {
    let mut hall = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let f: EntryFile = serde_json::from_str(line)
            .map_err(|e| anyhow::anyhow!("{name}:{}: not a hall-of-fame entry: {e}", i + 1))?;
        hall.push(HallEntry::from_file(f, caps).map_err(|e| anyhow::anyhow!("{name}:{}: {e:#}", i + 1))?);
    }
    check_order(&hall, None).map_err(|e| anyhow::anyhow!("{name}: {e:#}"))?;
    if hall.is_empty() {
        bail!("{name}: the hall of fame is empty (the run has not finished a generation)");
    }
    Ok(hall)
}

/// `count` entries evenly spaced over the hall, the last included (fewer when the hall is shorter).
pub fn spaced(hall_len: usize, count: usize) -> Vec<usize> {
    let mut v: Vec<usize> =
        (1..=count).map(|i| (i * hall_len).div_ceil(count).saturating_sub(1)).filter(|_| hall_len > 0).collect();
    v.dedup();
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spaced_entries_end_at_the_last_and_never_repeat() {
        assert_eq!(spaced(300, 4), vec![74, 149, 224, 299]);
        assert_eq!(spaced(3, 8), vec![0, 1, 2]);
        assert_eq!(spaced(1, 8), vec![0]);
        assert!(spaced(0, 8).is_empty());
        for n in 1..50 {
            let s = spaced(n, 8);
            assert_eq!(*s.last().unwrap(), n - 1);
            assert!(s.windows(2).all(|w| w[0] < w[1]));
        }
    }
}
