//! The throughput workload shared by `ctf bench` and the criterion bench: a batch of games in world 07,
//! both teams played by random networks of a fixed size (default about 50 connections).

pub mod peers;

use crate::config::ValidConfig;
use crate::game::{Batch, Controller, GameSpec};
use crate::net::Genome;
use crate::rng::{derive, Rng};
use std::sync::Arc;

/// A batch of `games` games between random networks of `connections` connections and 2 hidden
/// neurons, each game with its own pair of genomes and its own start.
pub fn workload(cfg: &ValidConfig, games: usize, connections: usize, seed: u64) -> anyhow::Result<Batch> {
    let world = crate::world::resolve("07")?;
    let specs: Vec<GameSpec> = (0..games as u64)
        .map(|i| {
            let mut rng = Rng::new(derive(seed, i), 0x42454e43);
            let red = Arc::new(Genome::random(&mut rng, 2, connections));
            let green = Arc::new(Genome::random(&mut rng, 2, connections));
            GameSpec { world: 0, start_seed: derive(seed, i), red: Controller::Net(red), green: Controller::Net(green) }
        })
        .collect();
    Batch::new(cfg, &[world], &specs)
}
