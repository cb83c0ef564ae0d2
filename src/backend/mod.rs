//! Backends play batches of games. Every backend gives identical results for the same batch (SPEC §5);
//! the conformance tests in `tests/` hold each one to that.

pub mod cpu;

use crate::game::Batch;
use anyhow::Result;

pub trait Backend: Send + Sync {
    /// What runs the games, e.g. "cpu (rayon, 2 threads)".
    fn name(&self) -> String;
    /// Play at most `steps` more steps of every running game of the batch, in place.
    fn play_steps(&self, batch: &mut Batch, steps: u32) -> Result<()>;
    /// Play every game of the batch to its end, in place.
    fn play(&self, batch: &mut Batch) -> Result<()> {
        self.play_steps(batch, u32::MAX)
    }
}

/// The backend named on the command line.
pub fn select(name: &str, threads: Option<usize>) -> Result<Box<dyn Backend>> {
    match name {
        "cpu" | "auto" => Ok(Box::new(cpu::CpuBackend::new(threads)?)),
        "gpu" => anyhow::bail!("--backend gpu: this build has no GPU backend yet; use --backend cpu"),
        other => anyhow::bail!("unknown backend {other:?}: expected cpu, gpu or auto"),
    }
}
