//! Checkpoints: the whole state of a run between generations, as one JSON text (src/rundir.rs writes it
//! atomically and reads it back). A resumed run continues exactly as an uninterrupted one (tested). A
//! corrupt checkpoint, or one written with another config, is refused with the reason, and nothing is
//! changed.
//!
//! Version 2 adds the hall of fame. A version 1 checkpoint (written before coevolution existed) is a
//! `method = "paper"` run with an empty hall before its checkpointed generation; it resumes as such, and
//! a resume with any other method is refused naming the key. Version 3 adds `coevolution.variation`:
//! a version 2 coevolution run was made with `variation = "mutation"`, and resumes only with it.
//! Version 4 makes generated training mazes the default (`coevolution.generated_mazes` 8, new key
//! `maze_shapes`): an older checkpoint's config without these keys had none (0, "world-7").

use super::hall::{self, EntryFile};
use super::{Best, Evolution};
use crate::config::{Config, ValidConfig};
use crate::config::{Method, Variation};
use crate::net::Genome;
use anyhow::{bail, Result};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

const FORMAT: &str = "ctf-evo checkpoint";

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct BestFile {
    generation: u32,
    world: usize,
    fitness: f64,
    genome: serde_json::Value,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CheckpointFile {
    format: String,
    version: u32,
    config: Config,
    generation: u32,
    world: usize,
    graduations: u32,
    first_win_win: Option<u32>,
    best: Option<BestFile>,
    population: Vec<serde_json::Value>,
    #[serde(default)]
    hall: Vec<EntryFile>,
}

/// The checkpoint of `e` as JSON text.
pub fn to_json(e: &Evolution) -> Result<String> {
    let f = CheckpointFile {
        format: FORMAT.into(),
        version: 4,
        config: (*e.cfg).clone(),
        generation: e.generation,
        world: e.world,
        graduations: e.graduations,
        first_win_win: e.first_win_win,
        best: e.best.as_ref().map(|b| BestFile {
            generation: b.generation,
            world: b.world,
            fitness: b.fitness,
            genome: b.genome.to_value(),
        }),
        population: e.population.iter().map(|g| g.to_value()).collect(),
        hall: e.hall.iter().map(|h| h.to_file()).collect(),
    };
    Ok(serde_json::to_string(&f)?)
}

/// The settings that may differ between a checkpoint and the run that resumes it: where to stop and
/// how often to checkpoint. Everything else changes the trajectory and must match.
fn comparable(c: &Config) -> Config {
    let mut c = c.clone();
    c.evolve.generations = 0;
    c.evolve.checkpoint_every = 0;
    // the paper method uses none of coevolution's options
    if c.evolve.method == Method::Paper {
        c.coevolution = Default::default();
    }
    c
}

/// The keys whose values differ between a run's config and the config now, beyond where to stop and
/// how often to checkpoint: empty when `now` continues the run of `then`.
pub fn run_differences(then: &Config, now: &Config) -> Vec<String> {
    crate::config::differences(&comparable(then), &comparable(now), "then")
}

/// A run from checkpoint text, checked against the config of the run that resumes it and against the
/// worlds: every index, length and count. Errors name what is wrong; the caller names the file.
pub fn from_json(text: &str, cfg: &ValidConfig, worlds: Vec<crate::world::World>) -> Result<Evolution> {
    let value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| anyhow::anyhow!("corrupt checkpoint: {e}"))?;
    let mut f: CheckpointFile =
        serde_json::from_value(value.clone()).map_err(|e| anyhow::anyhow!("corrupt checkpoint: {e}"))?;
    if f.format != FORMAT || !(1..=4).contains(&f.version) {
        bail!("not a ctf-evo checkpoint of version 1 to 4 (format {:?}, version {})", f.format, f.version);
    }
    if f.version <= 3 {
        f.config.older_defaults(|key| value["config"]["coevolution"].get(key).is_some());
    }
    if f.version == 1 {
        f.config.evolve.method = Method::Paper;
    }
    if f.version <= 2 {
        f.config.coevolution.variation = Variation::Mutation;
    }
    let diffs = crate::config::differences(&comparable(&f.config), &comparable(cfg), "in the checkpoint");
    if !diffs.is_empty() {
        let old = match f.version {
            1 => "\n  (a run directory of an older version resumes only as method = \"paper\": pass --method paper)",
            2 => "\n  (a coevolution run of an older version resumes only with coevolution.variation = \"mutation\" in --config)",
            _ => "",
        };
        bail!(
            "the checkpoint was written with another config, so resuming would not continue that run:\n  {}{old}",
            diffs.join("\n  ")
        );
    }
    let n = cfg.evolve.population as usize;
    if f.population.len() != n || f.world >= worlds.len() {
        bail!("corrupt checkpoint: {} individuals (expected {n}), world {}", f.population.len(), f.world);
    }
    let genome = |v: serde_json::Value, what: &str| {
        Genome::from_value(v, &cfg.net).map(Arc::new).map_err(|e| anyhow::anyhow!("corrupt checkpoint: {what}: {e}"))
    };
    let population = f
        .population
        .into_iter()
        .enumerate()
        .map(|(i, v)| genome(v, &format!("individual {i}")))
        .collect::<Result<Vec<_>>>()?;
    if f.hall.len() > f.generation as usize {
        bail!("corrupt checkpoint: a hall of fame of {} entries at generation {}", f.hall.len(), f.generation);
    }
    let hall = f
        .hall
        .into_iter()
        .map(|h| hall::HallEntry::from_file(h, &cfg.net))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| anyhow::anyhow!("corrupt checkpoint: hall of fame: {e:#}"))?;
    hall::check_order(&hall, (!hall.is_empty()).then_some(f.generation))
        .map_err(|e| anyhow::anyhow!("corrupt checkpoint: hall of fame: {e:#}"))?;
    let best = match f.best {
        Some(b) if b.world >= worlds.len() || b.generation == 0 || b.generation > f.generation => bail!(
            "corrupt checkpoint: best from generation {} in world {} (the run is at generation {}, {} worlds)",
            b.generation,
            b.world,
            f.generation,
            worlds.len()
        ),
        Some(b) => Some(Best {
            generation: b.generation,
            world: b.world,
            fitness: b.fitness,
            genome: genome(b.genome, "best")?,
        }),
        None => None,
    };
    Ok(Evolution {
        layouts: crate::world::maze_layouts()[..cfg.evolve.maze_layouts as usize].to_vec(),
        cfg: cfg.clone(),
        worlds,
        generation: f.generation,
        world: f.world,
        population,
        best,
        first_win_win: f.first_win_win,
        graduations: f.graduations,
        hall,
    })
}
