//! What the commands share: the config and backend options every command takes ([`Common`]), the
//! interrupt flag that Ctrl-C sets, the seed of the tournament's starts, and the median.

use anyhow::{Context, Result};
use clap::Args;
use ctf_evo::backend::{self, Backend};
use ctf_evo::config::{Config, ValidConfig};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

/// The seed of `ctf tournament`'s starts (its default), and of the champion's recorded games.
pub const TOURNAMENT_SEED: u64 = 240;

/// Set by the Ctrl-C handler of `ctf evolve` and `ctf sweep`: stop after the current generation,
/// checkpointing first.
pub static INTERRUPT: AtomicBool = AtomicBool::new(false);

#[derive(Args, Clone)]
pub struct Common {
    /// A TOML config with game and network parameters (defaults for anything it leaves out).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Robots per team (1 to 8); overrides the config.
    #[arg(long)]
    pub team_size: Option<u32>,
    /// Steps after which a game is a draw; overrides the config.
    #[arg(long)]
    pub max_steps: Option<u32>,
    /// cpu, gpu or auto.
    #[arg(long, default_value = "auto")]
    pub backend: String,
    /// CPU threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

impl Common {
    /// The config file (or the defaults) with the command line's values applied, checked once.
    pub fn config(&self) -> Result<ValidConfig> {
        self.config_with(|_| Ok(()))
    }

    /// As [`Common::config`], with a command's own values applied by `edit` before the check.
    pub fn config_with(&self, edit: impl FnOnce(&mut Config) -> Result<()>) -> Result<ValidConfig> {
        self.config_over(None, edit)
    }

    /// As [`Common::config_with`], on `base` (a run's own config.toml) where no `--config` is given.
    pub fn config_over(
        &self,
        base: Option<&Path>,
        edit: impl FnOnce(&mut Config) -> Result<()>,
    ) -> Result<ValidConfig> {
        self.config_from(self.config.as_deref().or(base), false, edit)
    }

    /// [`CommonArgs::config_over`] a run's own config.toml ([`Config::read_run`]: a run of an older
    /// version keeps the values it was made with).
    pub fn config_over_run(&self, own: &Path, edit: impl FnOnce(&mut Config) -> Result<()>) -> Result<ValidConfig> {
        self.config_from(Some(own), true, edit)
    }

    fn config_from(
        &self,
        file: Option<&Path>,
        run: bool,
        edit: impl FnOnce(&mut Config) -> Result<()>,
    ) -> Result<ValidConfig> {
        let mut cfg = match file {
            Some(p) if run => Config::read_run(p)?,
            Some(p) => Config::read(p)?,
            None => Config::default(),
        };
        if let Some(k) = self.team_size {
            cfg.game.team_size = k;
        }
        if let Some(m) = self.max_steps {
            cfg.game.max_steps = m;
        }
        edit(&mut cfg)?;
        cfg.validated().with_context(|| match file {
            Some(p) => format!("{}: invalid config (with the command line's values)", p.display()),
            None => "invalid parameters".to_string(),
        })
    }

    pub fn backend(&self) -> Result<Box<dyn Backend>> {
        backend::select(&self.backend, self.threads)
    }
}

/// The median of `v` (sorted in place); NaN-free input.
pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// Games a request played in batches takes at once: `CTF_CHUNK_GAMES` if set (to try chunking on
/// small requests), else `default` (what [`ctf_evo::memory::CHUNK_BYTES`] holds).
pub fn chunk_games(default: u64) -> Result<u64> {
    match std::env::var("CTF_CHUNK_GAMES") {
        Ok(v) => match v.parse::<u64>() {
            Ok(n) if n > 0 => Ok(n),
            _ => anyhow::bail!("CTF_CHUNK_GAMES={v:?} is not a number of games (1 or more)"),
        },
        Err(_) => Ok(default),
    }
}
