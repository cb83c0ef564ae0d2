//! What plays a side, from its name on a command line or in Python: `kb`, `idle`, `oracle` (the
//! map-aware ceiling, src/oracle.rs), `random:SEED`, a genome file, or `RUN/hall.jsonl@GENERATION` (a
//! hall-of-fame entry of a run).

use crate::game::Controller;
use crate::net::{Genome, NetConfig};
use anyhow::{bail, Context, Result};
use std::path::Path;
use std::sync::Arc;

/// The controller `s` names; a file is read and checked against the network caps `caps`.
pub fn parse(s: &str, caps: &NetConfig) -> Result<Controller> {
    Ok(match s {
        "kb" => Controller::Kb,
        "idle" => Controller::Idle,
        "oracle" => Controller::Oracle,
        _ => {
            if let Some(seed) = s.strip_prefix("random:") {
                let seed: u64 =
                    seed.parse().with_context(|| format!("controller {s:?}: the seed must be a whole number"))?;
                Controller::Net(Arc::new(Genome::random_default(seed)))
            } else if Path::new(s).exists() {
                Controller::Net(Arc::new(Genome::load(Path::new(s), caps)?))
            } else if let Some((file, g)) = s.rsplit_once('@').filter(|(f, _)| Path::new(f).exists()) {
                let g: u32 =
                    g.parse().with_context(|| format!("controller {s:?}: after @ comes a generation number"))?;
                let hall = crate::rundir::load_hall(Path::new(file), caps)?;
                let e = hall.iter().find(|h| h.generation == g).with_context(|| {
                    format!(
                        "controller {s:?}: {file} holds generations {} to {}",
                        hall[0].generation,
                        hall[hall.len() - 1].generation
                    )
                })?;
                Controller::Net(e.genome.clone())
            } else {
                bail!("unknown controller {s:?}: expected kb, idle, oracle, random:SEED, a genome file or RUN/hall.jsonl@GENERATION")
            }
        }
    })
}
