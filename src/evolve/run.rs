//! A run directory: what `ctf evolve` reads and writes around the evolution itself.
//!
//! - `config.toml`: the full config of the run;
//! - `generations.csv`: one row per generation, appended and flushed as it goes;
//! - `best.json`: the fittest genome so far (a genome file for `play` and `tournament`);
//! - `checkpoint.json`: the state after the last checkpointed generation (atomic);
//! - `training.svg`, `training.png`: the Figure 5 panels;
//! - `run.json`: a summary (best fitness and where, first win-win, graduations).
//!
//! Resuming truncates `generations.csv` to the checkpoint's generation and continues; every row but the
//! `seconds` column is then identical to an uninterrupted run's.

use super::{checkpoint, Evolution, GenerationStats};
use crate::backend::Backend;
use crate::config::Config;
use crate::report::{write_atomic, write_picture};
use anyhow::{bail, Context, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

pub const CSV_HEADER: &str = "generation,world,best,mean,worst,wins,draws,games,seconds";

pub fn csv_row(s: &GenerationStats) -> String {
    format!("{},{},{},{},{},{},{},{},{:.3}", s.generation, s.world, s.best, s.mean, s.worst, s.wins, s.draws, s.games, s.seconds)
}

/// Parse the rows of a `generations.csv` (after its header).
pub fn parse_csv(text: &str, path: &Path) -> Result<Vec<GenerationStats>> {
    let mut lines = text.lines();
    if lines.next() != Some(CSV_HEADER) {
        bail!("{}: not a generations.csv (the first line must be {CSV_HEADER:?})", path.display());
    }
    lines
        .enumerate()
        .map(|(i, l)| {
            let f: Vec<&str> = l.split(',').collect();
            let bad = || anyhow::anyhow!("{}:{}: malformed row {l:?}", path.display(), i + 2);
            if f.len() != 9 {
                return Err(bad());
            }
            let num = |k: usize| f[k].parse::<f64>().map_err(|_| bad());
            let int = |k: usize| f[k].parse::<u32>().map_err(|_| bad());
            Ok(GenerationStats {
                generation: int(0)?,
                world: f[1].to_string(),
                best: num(2)?,
                mean: num(3)?,
                worst: num(4)?,
                wins: int(5)?,
                draws: int(6)?,
                games: int(7)?,
                seconds: num(8)?,
                robot_steps: 0,
                graduated: false,
            })
        })
        .collect()
}

pub struct RunOptions {
    pub out: PathBuf,
    pub resume: bool,
    pub progress: bool,
    /// Set (by a Ctrl-C handler) to stop after the current generation, checkpointing first.
    pub interrupt: &'static AtomicBool,
}

/// How a run ended.
#[derive(Debug, Clone)]
pub struct RunSummary {
    pub generations: u32,
    pub interrupted: bool,
    pub best_fitness: Option<f64>,
    pub first_win_win: Option<u32>,
    pub graduations: u32,
    pub robot_steps: u64,
    pub seconds: f64,
}

struct Paths {
    csv: PathBuf,
    checkpoint: PathBuf,
    best: PathBuf,
    config: PathBuf,
    summary: PathBuf,
}

impl Paths {
    fn new(dir: &Path) -> Paths {
        Paths {
            csv: dir.join("generations.csv"),
            checkpoint: dir.join("checkpoint.json"),
            best: dir.join("best.json"),
            config: dir.join("config.toml"),
            summary: dir.join("run.json"),
        }
    }
}

fn write_outputs(e: &Evolution, rows: &[GenerationStats], dir: &Path, p: &Paths, backend: &str) -> Result<()> {
    checkpoint::save(e, &p.checkpoint)?;
    if let Some(b) = &e.best {
        b.genome.save(&p.best)?;
    }
    let names: Vec<String> = e.worlds.iter().map(|w| w.name.clone()).collect();
    let title = format!("{} evolution, seed {}, population {}", e.mode.name(), e.cfg.evolve.seed, e.population.len());
    let svg = crate::plot::training_svg(&title, rows, &names);
    write_picture(&dir.join("training.svg"), &svg)?;
    write_picture(&dir.join("training.png"), &svg)?;
    let summary = serde_json::json!({
        "mode": e.mode.name(), "seed": e.cfg.evolve.seed, "population": e.population.len(),
        "generations": e.generation, "backend": backend,
        "best": e.best.as_ref().map(|b| serde_json::json!({"fitness": b.fitness, "generation": b.generation, "world": e.worlds[b.world].name})),
        "first_win_win": e.first_win_win, "graduations": e.graduations,
        "current_world": e.worlds[e.world].name,
    });
    write_atomic(&p.summary, serde_json::to_string_pretty(&summary)?.as_bytes())
}

/// Run (or resume) an evolution in `opts.out` until `cfg.evolve.generations` or an interrupt.
pub fn run(cfg: &Config, opts: &RunOptions, backend: &dyn Backend) -> Result<RunSummary> {
    let dir = &opts.out;
    let p = Paths::new(dir);
    let worlds = crate::world::training_worlds();
    let (mut e, mut rows) = if opts.resume {
        if !p.checkpoint.exists() {
            bail!("{}: no checkpoint to resume from", p.checkpoint.display());
        }
        let e = checkpoint::load(&p.checkpoint, cfg, worlds)?;
        let text = std::fs::read_to_string(&p.csv).with_context(|| format!("{}: cannot read", p.csv.display()))?;
        let mut rows = parse_csv(&text, &p.csv)?;
        if rows.len() < e.generation as usize || rows.iter().take(e.generation as usize).enumerate().any(|(i, r)| r.generation != i as u32 + 1) {
            bail!("{}: holds {} rows but the checkpoint is at generation {}: the files do not belong together", p.csv.display(), rows.len(), e.generation);
        }
        rows.truncate(e.generation as usize);
        // drop the rows of generations played after the checkpoint: they will be played again
        let mut kept = String::from(CSV_HEADER);
        kept.push('\n');
        for line in text.lines().skip(1).take(e.generation as usize) {
            kept.push_str(line);
            kept.push('\n');
        }
        write_atomic(&p.csv, kept.as_bytes())?;
        (e, rows)
    } else {
        if p.checkpoint.exists() || p.csv.exists() {
            bail!("{} already holds a run: continue it with --resume, or choose another --out", dir.display());
        }
        let e = Evolution::new(cfg, worlds)?;
        std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
        write_atomic(&p.csv, format!("{CSV_HEADER}\n").as_bytes())?;
        (e, Vec::new())
    };
    write_atomic(&p.config, toml::to_string(cfg)?.as_bytes())?;

    let total = cfg.evolve.generations;
    let bar = if opts.progress { indicatif::ProgressBar::new(total as u64) } else { indicatif::ProgressBar::hidden() };
    bar.set_style(indicatif::ProgressStyle::with_template("{bar:30} gen {pos}/{len} {msg} [{elapsed}<{eta}]").expect("valid template"));
    bar.set_position(e.generation as u64);
    let mut csv = std::fs::OpenOptions::new().append(true).open(&p.csv).with_context(|| format!("{}: cannot append", p.csv.display()))?;
    let t0 = std::time::Instant::now();
    let mut robot_steps = 0u64;
    let mut interrupted = false;
    while e.generation < total {
        if opts.interrupt.load(Ordering::SeqCst) {
            interrupted = true;
            break;
        }
        let s = e.step(backend)?;
        robot_steps += s.robot_steps;
        writeln!(csv, "{}", csv_row(&s)).and_then(|_| csv.flush()).with_context(|| format!("{}: cannot append", p.csv.display()))?;
        bar.set_position(e.generation as u64);
        bar.set_message(format!(
            "{} best {:.2} wins {}/{} {:.0} games/s",
            s.world,
            s.best,
            s.wins,
            s.games,
            s.games as f64 / s.seconds.max(1e-9)
        ));
        rows.push(s);
        if e.generation % cfg.evolve.checkpoint_every == 0 {
            write_outputs(&e, &rows, dir, &p, &backend.name())?;
        }
    }
    bar.finish_and_clear();
    write_outputs(&e, &rows, dir, &p, &backend.name())?;
    Ok(RunSummary {
        generations: e.generation,
        interrupted,
        best_fitness: e.best.as_ref().map(|b| b.fitness),
        first_win_win: e.first_win_win,
        graduations: e.graduations,
        robot_steps,
        seconds: t0.elapsed().as_secs_f64(),
    })
}
