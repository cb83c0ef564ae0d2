//! Sweeps: many evolutions at once, every cell of seeds × modes × population sizes × team sizes, their
//! generations played in shared batches ([`crate::evolve::run::run_together`]), each cell in its own
//! run directory (`cells/<name>/`, as `ctf evolve` writes it), then one tournament of every cell's best
//! against the knowledge-based controller and a `summary.csv` / `summary.png` comparing the cells.
//!
//! A sweep file is a config file (the base of every cell) with a `[sweep]` table of axes:
//!
//! ```toml
//! [sweep]
//! seeds = [1, 2]                        # or "1..8" (inclusive)
//! modes = ["incremental", "all-in-one"]
//! populations = [40, 80]
//! team_sizes = [3]
//! generations = 100
//! tournament_games = 240
//!
//! [evolve]
//! checkpoint_every = 10
//! ```
//!
//! `--shard K/N` keeps cells K, K+N, K+2N, … (1-based) so N machines can share a sweep; `merge` joins
//! the shards' summaries.

use crate::config::{
    CoevolutionConfig, Config, EvolveConfig, FitnessConfig, GameConfig, Mode, MutationConfig, NetConfig, SenseConfig,
    ValidConfig,
};
use crate::eval::Record;
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

mod file;
mod summary;

pub use file::{load, parse_seeds, Axes, Seeds};
pub use summary::{merge, parse_summary, write_summary, Manifest, SummaryRow, MANIFEST_FORMAT, SUMMARY_HEADER};

/// A sweep: the axes over a base config.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sweep {
    pub axes: Axes,
    pub base: Config,
}

/// One cell of a sweep: its name (the directory under `cells/`) and its full config.
#[derive(Debug, Clone)]
pub struct Cell {
    pub index: usize,
    pub name: String,
    pub cfg: ValidConfig,
}

impl Sweep {
    /// Every cell, in a fixed order: team size, mode, population, seed. An axis that is empty, or a
    /// cell whose config is invalid, is an error naming the axis.
    pub fn cells(&self) -> Result<Vec<Cell>> {
        let a = &self.axes;
        let seeds = a.seeds.list().context("sweep.seeds")?;
        for (name, empty) in [
            ("seeds", seeds.is_empty()),
            ("modes", a.modes.is_empty()),
            ("populations", a.populations.is_empty()),
            ("team_sizes", a.team_sizes.is_empty()),
        ] {
            if empty {
                bail!("sweep.{name} is empty: every axis needs at least one value");
            }
        }
        if a.generations == 0 {
            bail!("sweep.generations must be at least 1");
        }
        let modes = a.modes.iter().map(|m| Mode::parse(m).context("sweep.modes")).collect::<Result<Vec<_>>>()?;
        let mut cells = Vec::new();
        for &k in &a.team_sizes {
            for &m in &modes {
                for &p in &a.populations {
                    for &s in &seeds {
                        let mut cfg = self.base.clone();
                        cfg.game.team_size = k;
                        cfg.evolve.mode = m;
                        cfg.evolve.population = p;
                        cfg.evolve.seed = s;
                        cfg.evolve.generations = a.generations;
                        let name = format!("{}-p{p}-t{k}-s{s}", m.name());
                        let axis = if cfg.game.team_size != self.base.game.team_size && !(1..=8).contains(&k) {
                            "team_sizes"
                        } else {
                            "populations"
                        };
                        let cfg = cfg.validated().with_context(|| format!("sweep.{axis}: cell {name}"))?;
                        cells.push(Cell { index: cells.len(), name, cfg });
                    }
                }
            }
        }
        let mut names: Vec<&str> = cells.iter().map(|c| c.name.as_str()).collect();
        names.sort_unstable();
        if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
            bail!("sweep: cell {} appears twice (an axis repeats a value)", w[0]);
        }
        Ok(cells)
    }

    /// The sweep with its seeds as a list, so that "1..2" and [1, 2] are the same sweep.
    fn normalized(&self) -> Sweep {
        let mut norm = self.clone();
        if let Ok(list) = norm.axes.seeds.list() {
            norm.axes.seeds = Seeds::List(list);
        }
        norm
    }

    /// A fingerprint of the sweep: shards and resumes must agree on it.
    pub fn fingerprint(&self) -> String {
        let text = serde_json::to_string(&self.normalized()).expect("a sweep serializes");
        format!("{:016x}", crate::fixed::fnv1a(text.as_bytes(), crate::fixed::FNV_OFFSET))
    }

    /// The axes and config keys in which `self` and `now` differ, as "key = self's LABEL, now's now".
    pub fn differences(&self, now: &Sweep, label: &str) -> Vec<String> {
        crate::config::differences(&self.normalized(), &now.normalized(), label)
    }
}

/// `K/N`: shard K (1-based) of N.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

impl Shard {
    pub fn parse(s: &str) -> Result<Shard> {
        let bad = || anyhow::anyhow!("--shard {s:?}: expected K/N with 1 <= K <= N, e.g. 2/8");
        let (k, n) = s.split_once('/').ok_or_else(bad)?;
        let (k, n): (usize, usize) = (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
        if k == 0 || n == 0 || k > n {
            return Err(bad());
        }
        Ok(Shard { k, n })
    }
    /// Cells K-1, K-1+N, …: round robin, so every shard gets a share of each population size.
    pub fn keeps(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }
}

/// Bytes one individual may need while its generation is played: its genome with the networks at the
/// caps (held on the host and packed into the batch) and its share of the batch's games.
pub fn bytes_per_individual(cfg: &Config) -> u64 {
    let (conns, neurons) = (cfg.net.max_connections as u64, cfg.net.max_hidden as u64 + 2);
    let genome = conns * 16 + neurons * 8 + 256; // the genome (16 B per connection) and its Arc/Vec headers
    let packed = conns * 8 + neurons * 8 + 16; // its CSR arrays in the batch
    let k = cfg.game.team_size as u64;
    let games = cfg.evolve.pairs_per_generation as u64; // an individual's share of the reciprocal games
    let per_game = 64 + 32 + 2 * k * (40 + 16) + 2 * k * neurons * 4;
    genome + packed + games * per_game
}

/// Memory this machine has available, from /proc/meminfo (None where it cannot be read).
pub fn available_memory() -> Option<u64> {
    crate::memory::available()
}

/// Refuse, before any work, cells that cannot fit: the sum over the cells run together of their
/// populations' bytes at the caps against `available` bytes.
pub fn check_memory(cells: &[Cell], available: u64) -> Result<()> {
    let need: u64 = cells.iter().map(|c| c.cfg.evolve.population as u64 * bytes_per_individual(&c.cfg)).sum();
    if need > available {
        let worst =
            cells.iter().max_by_key(|c| c.cfg.evolve.population as u64 * bytes_per_individual(&c.cfg)).expect("cells");
        bail!(
            "the sweep may need {:.1} GB ({} B per individual with networks at the caps of net.max_connections = {} and net.max_hidden = {}; cell {} alone {:.1} GB), but {:.1} GB is available: lower the populations or the caps, or shard the sweep",
            need as f64 / 1e9,
            bytes_per_individual(&worst.cfg),
            worst.cfg.net.max_connections,
            worst.cfg.net.max_hidden,
            worst.name,
            worst.cfg.evolve.population as f64 * bytes_per_individual(&worst.cfg) as f64 / 1e9,
            available as f64 / 1e9
        );
    }
    Ok(())
}

/// How a sweep run ended.
pub struct SweepOutcome {
    pub interrupted: bool,
    pub rows: Vec<SummaryRow>,
    pub seconds: f64,
    pub host_seconds: f64,
    pub robot_steps: u64,
}

/// Run (or, with `resume`, continue) the cells of `sweep` kept by `shard` in `out`: `sweep.json`,
/// `cells/<name>/` per cell, and when every cell is done the tournament and `summary.csv`/`.png`.
pub fn run(
    sweep: &Sweep,
    shard: Option<Shard>,
    out: &Path,
    resume: bool,
    progress: bool,
    interrupt: &std::sync::atomic::AtomicBool,
    backend: &dyn crate::backend::Backend,
) -> Result<SweepOutcome> {
    use crate::evolve::run::run_together;
    use crate::rundir::{Open, RunDir};
    let cells: Vec<Cell> = sweep.cells()?.into_iter().filter(|c| shard.is_none_or(|s| s.keeps(c.index))).collect();
    if cells.is_empty() {
        bail!(
            "shard {} of {} holds no cells: the sweep has only {} cells",
            shard.map_or(0, |s| s.k),
            shard.map_or(0, |s| s.n),
            sweep.cells()?.len()
        );
    }
    if let Some(avail) = available_memory() {
        check_memory(&cells, avail)?;
    }
    let manifest = Manifest {
        format: MANIFEST_FORMAT.into(),
        fingerprint: sweep.fingerprint(),
        shard,
        cells: cells.iter().map(|c| c.name.clone()).collect(),
        sweep: sweep.clone(),
    };
    // the sweep's folder, before its manifest is read; each cell takes its own (RunDir::open)
    if resume && !out.is_dir() {
        bail!("{}: no sweep to resume", out.join("sweep.json").display());
    }
    let _lock = crate::lock::DirLock::create(out)?;
    let mpath = out.join("sweep.json");
    if mpath.exists() {
        if !resume {
            bail!("{} already holds a sweep: continue it with --resume, or choose another --out", out.display());
        }
        let old = Manifest::load(&mpath)?;
        if old.shard != manifest.shard {
            bail!(
                "{}: holds another shard ({:?}; this one {:?}); the files were left as they are",
                mpath.display(),
                old.shard,
                manifest.shard
            );
        }
        // compared as this version reads both, not by the fingerprint written then, so that a sweep
        // made before a config key was added still resumes
        if old.sweep.fingerprint() != manifest.fingerprint {
            let diffs = old.sweep.differences(sweep, "in the directory");
            bail!(
                "{}: holds a different sweep; the files were left as they are. What differs (set the directory's values in the sweep file or flags to continue it):\n  {}",
                mpath.display(),
                diffs.join("\n  ")
            );
        }
    } else if resume {
        bail!("{}: no sweep to resume", mpath.display());
    }
    std::fs::create_dir_all(out).with_context(|| format!("{}: cannot create", out.display()))?;
    crate::report::write_atomic(&mpath, serde_json::to_string_pretty(&manifest)?.as_bytes())?;
    let dirs = cells
        .iter()
        .map(|c| {
            RunDir::open(&c.cfg, &out.join("cells").join(&c.name), if resume { Open::ResumeOrNew } else { Open::New })
        })
        .collect::<Result<Vec<_>>>()?;
    let t0 = std::time::Instant::now();
    let runs = run_together(dirs, progress, interrupt, backend)?;
    let robot_steps = runs.iter().map(|r| r.robot_steps).sum();
    let host_seconds = runs.first().map_or(0.0, |r| r.host_seconds);
    if runs.iter().any(|r| r.interrupted) {
        return Ok(SweepOutcome {
            interrupted: true,
            rows: Vec::new(),
            seconds: t0.elapsed().as_secs_f64(),
            host_seconds,
            robot_steps,
        });
    }
    // every cell's final record, from its generations.csv (a resumed cell holds the earlier rows too)
    let mut rows: Vec<SummaryRow> = Vec::new();
    for (c, r) in cells.iter().zip(&runs) {
        let p = out.join("cells").join(&c.name).join("generations.csv");
        let text = std::fs::read_to_string(&p).with_context(|| format!("{}: cannot read", p.display()))?;
        let gens = crate::rundir::parse_csv(&text, &p)?;
        let e = &c.cfg.evolve;
        rows.push(SummaryRow {
            cell: c.name.clone(),
            mode: e.mode.name().to_string(),
            population: e.population,
            team_size: c.cfg.game.team_size,
            seed: e.seed,
            generations: r.generations,
            final_best: gens.last().map_or(f64::NAN, |g| g.best),
            best_ever: r.best_fitness.unwrap_or(f64::NAN),
            first_win_win: r.first_win_win,
            graduations: r.graduations,
            kb_games: 0,
            kb_wins: 0,
            kb_losses: 0,
            kb_draws: 0,
        });
    }
    // the tournaments, one batch per team size
    let games = sweep.axes.tournament_games as usize;
    if games > 0 {
        let world = crate::world::evaluation_world();
        let mut sizes: Vec<u32> = cells.iter().map(|c| c.cfg.game.team_size).collect();
        sizes.sort_unstable();
        sizes.dedup();
        for k in sizes {
            // each cell's champion (as its method and champion rule chose it), or its best genome where it has none
            let pick = |i: usize| runs[i].champion.as_ref().map(|c| c.1.clone()).or_else(|| runs[i].best.clone());
            let idx: Vec<usize> =
                (0..cells.len()).filter(|&i| cells[i].cfg.game.team_size == k && pick(i).is_some()).collect();
            let Some(&first) = idx.first() else { continue };
            let ctrls: Vec<(String, crate::game::Controller)> = idx
                .iter()
                .map(|&i| (cells[i].name.clone(), crate::game::Controller::Net(pick(i).expect("picked"))))
                .collect();
            let recs = crate::eval::tournament(
                &cells[first].cfg,
                &world,
                &ctrls,
                &crate::game::Controller::Kb,
                games,
                240,
                backend,
            )?;
            for (&i, rec) in idx.iter().zip(recs) {
                (rows[i].kb_games, rows[i].kb_wins, rows[i].kb_losses, rows[i].kb_draws) =
                    (rec.games, rec.wins, rec.losses, rec.draws);
            }
        }
    }
    let title = match shard {
        Some(s) => format!("Sweep shard {}/{}: each cell's champion against kb, {games} games", s.k, s.n),
        None => format!("Sweep: each cell's champion against kb, {games} games"),
    };
    write_summary(out, &rows, &title)?;
    Ok(SweepOutcome { interrupted: false, rows, seconds: t0.elapsed().as_secs_f64(), host_seconds, robot_steps })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_parse_as_lists_and_inclusive_ranges() {
        assert_eq!(parse_seeds("1..4").unwrap(), vec![1, 2, 3, 4]);
        assert_eq!(parse_seeds("3, 5,8").unwrap(), vec![3, 5, 8]);
        assert!(parse_seeds("4..1").is_err());
        assert!(parse_seeds("a..3").is_err());
    }

    #[test]
    fn shards_split_the_cells_round_robin_and_cover_them_once() {
        let s: Vec<Shard> = (1..=3).map(|k| Shard::parse(&format!("{k}/3")).unwrap()).collect();
        for i in 0..10 {
            assert_eq!(s.iter().filter(|sh| sh.keeps(i)).count(), 1);
        }
        assert!(s[0].keeps(0) && s[0].keeps(3) && s[1].keeps(1));
        for bad in ["0/3", "4/3", "1", "a/b", "1/0"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn cells_are_the_product_of_the_axes() {
        let mut sw = Sweep { axes: Axes::default(), base: Config::default() };
        let cells = sw.cells().unwrap();
        assert_eq!(cells.len(), 8);
        assert_eq!(cells[0].name, "incremental-p40-t3-s1");
        assert_eq!(cells[7].name, "all-in-one-p80-t3-s2");
        assert_eq!(cells[7].cfg.evolve.population, 80);
        assert_eq!(cells[7].cfg.evolve.mode, Mode::AllInOne);
        sw.axes.populations = vec![41];
        assert!(format!("{:#}", sw.cells().unwrap_err()).contains("sweep.populations"));
        sw.axes.populations = vec![40, 40];
        assert!(format!("{:#}", sw.cells().unwrap_err()).contains("twice"));
    }

    #[test]
    fn the_fingerprint_ignores_how_seeds_are_written_but_not_what_they_are() {
        let a = Sweep { axes: Axes { seeds: Seeds::Range("1..3".into()), ..Axes::default() }, base: Config::default() };
        let b = Sweep { axes: Axes { seeds: Seeds::List(vec![1, 2, 3]), ..Axes::default() }, base: Config::default() };
        let c = Sweep { axes: Axes { seeds: Seeds::List(vec![1, 2]), ..Axes::default() }, base: Config::default() };
        assert_eq!(a.fingerprint(), b.fingerprint());
        assert_ne!(a.fingerprint(), c.fingerprint());
    }

    #[test]
    fn memory_check_refuses_with_the_figure() {
        let sw = Sweep { axes: Axes { populations: vec![100_000], ..Axes::default() }, base: Config::default() };
        let cells = sw.cells().unwrap();
        let per = bytes_per_individual(&cells[0].cfg);
        assert!(per > 10_000 && per < 100_000, "{per}");
        assert!(check_memory(&cells, u64::MAX).is_ok());
        let e = format!("{:#}", check_memory(&cells, 1 << 30).unwrap_err());
        assert!(e.contains(&format!("{per} B per individual")) && e.contains("GB"), "{e}");
    }

    #[test]
    fn summary_rows_round_trip_through_csv() {
        let r = SummaryRow {
            cell: "incremental-p40-t3-s1".into(),
            mode: "incremental".into(),
            population: 40,
            team_size: 3,
            seed: 1,
            generations: 5,
            final_best: -0.25,
            best_ever: 3.0,
            first_win_win: Some(4),
            graduations: 2,
            kb_games: 240,
            kb_wins: 30,
            kb_losses: 90,
            kb_draws: 120,
        };
        let text =
            format!("{SUMMARY_HEADER}\n{}\n{}\n", r.csv(), SummaryRow { first_win_win: None, ..r.clone() }.csv());
        let back = parse_summary(&text, Path::new("s.csv")).unwrap();
        assert_eq!(back[0], r);
        assert_eq!(back[1].first_win_win, None);
        assert!(parse_summary("cell\n", Path::new("s.csv")).is_err());
    }
}
