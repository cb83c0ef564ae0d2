//! Backends play batches of games. Every backend gives identical results for the same batch (docs/NUMERICS.md);
//! the conformance tests in `tests/` hold each one to that.

pub mod cpu;
pub mod gpu;

use crate::game::{Batch, Outcome};
use anyhow::Result;

pub trait Backend: Send + Sync {
    /// What runs the games, e.g. "cpu (rayon, 2 threads)".
    fn name(&self) -> String;
    /// Play at most `steps` more steps of every running game of the batch, in place.
    fn play_steps(&self, batch: &mut Batch, steps: u32) -> Result<()>;
    /// Make ready whatever playing batches like `batch` needs (the GPU compiles its step for the batch's
    /// shape), so that a benchmark's timed runs measure only the play.
    fn prepare(&self, _batch: &Batch) -> Result<()> {
        Ok(())
    }
    /// Play every game of the batch to its end, in place.
    fn play(&self, batch: &mut Batch) -> Result<()> {
        self.play_steps(batch, u32::MAX)
    }
    /// Play every game of the batch to its end and return only the outcome records, what fitness and
    /// tournaments need: a GPU then reads back 32 bytes per game instead of the whole state.
    fn play_outcomes(&self, mut batch: Batch) -> Result<Vec<Outcome>> {
        self.play(&mut batch)?;
        Ok(batch.outcomes())
    }
}

/// The backend named on the command line: `cpu`; `gpu` (any adapter, software ones such as lavapipe
/// included); `auto` (a hardware GPU if there is one, else the CPU). Says which on stderr.
pub fn select(name: &str, threads: Option<usize>) -> Result<Box<dyn Backend>> {
    let b: Box<dyn Backend> = match name {
        "cpu" => Box::new(cpu::CpuBackend::new(threads)?),
        "gpu" => Box::new(gpu::GpuBackend::new(true).map_err(|e| anyhow::anyhow!("backend gpu: {e:#}"))?),
        "auto" => match gpu::GpuBackend::new(false).and_then(|g| g.check_step_builds().map(|()| g)) {
            Ok(g) => Box::new(g),
            Err(e) => {
                eprintln!("backend auto: {e:#}; using the CPU");
                Box::new(cpu::CpuBackend::new(threads)?)
            }
        },
        other => anyhow::bail!("unknown backend {other:?}: expected cpu, gpu or auto"),
    };
    if name != "cpu" {
        eprintln!("backend: {}", b.name());
    }
    Ok(b)
}
