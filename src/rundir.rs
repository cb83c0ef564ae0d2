//! A run directory: what `ctf evolve` reads and writes around the evolution itself, and nothing else
//! (the generation loop that fills it is [`crate::evolve::run`]).
//!
//! - `config.toml`: the full config of the run;
//! - `generations.csv`: one row per generation, appended and flushed as it goes;
//! - `best.json`: the fittest genome so far (a genome file for `play` and `tournament`);
//! - `checkpoint.json`: the state after the last checkpointed generation (atomic);
//! - `training.svg`, `training.png`: the Figure 5 panels;
//! - `run.json`: a summary (best fitness and where, first win-win, graduations, the champion's record);
//! - `champion.json`: at the end, the run's champion: with `method = "paper"` (or
//!   `coevolution.champion = "kb"`) the member of the final population (or the fittest genome so far)
//!   with the best record in a validation tournament against kb in world 07
//!   ([`crate::evolve::champion::pick_champion`]); with
//!   coevolution's default the winner of the kb-free champion panel ([`crate::evolve::panel::pick_champion`]);
//! - `hall.jsonl`: every generation's champion ([`crate::evolve::hall`]).
//!
//! Resuming truncates `generations.csv` to the checkpoint's generation and continues; every row but the
//! `seconds` column is then identical to an uninterrupted run's.

use crate::config::Method;
use crate::config::{Config, ValidConfig};
use crate::evolve::champion::{champion_rule, Champion};
use crate::evolve::{checkpoint, Evolution, GenerationStats};
use crate::lock::DirLock;
use crate::net::Genome;
use crate::report::{write_atomic, write_picture};
use anyhow::{bail, Context, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The paper method's columns (`seconds`, the wall clock, is always last).
pub const CSV_HEADER: &str = "generation,world,best,mean,worst,wins,draws,games,seconds";
/// Coevolution's columns: the paper's, then the progress records of the generation champion (empty
/// when not measured that generation) and the diversity measures, then `seconds`.
pub const CSV_HEADER_COEVOLUTION: &str =
    "generation,world,best,mean,worst,wins,draws,games,kb_wins,kb_losses,kb_draws,past_wins,past_losses,past_draws,distinct,distance,spread,seconds";

pub fn csv_header(m: Method) -> &'static str {
    match m {
        Method::Paper => CSV_HEADER,
        Method::Coevolution => CSV_HEADER_COEVOLUTION,
    }
}

pub fn csv_row(s: &GenerationStats) -> String {
    let mut f: Vec<String> = vec![
        s.generation.to_string(),
        s.world.clone(),
        s.best.to_string(),
        s.mean.to_string(),
        s.worst.to_string(),
        s.wins.to_string(),
        s.draws.to_string(),
        s.games.to_string(),
    ];
    if let Some(d) = &s.diversity {
        match &s.progress {
            Some(p) => f.extend(p.kb.iter().chain(&p.past).map(u32::to_string)),
            None => f.extend(std::iter::repeat_n(String::new(), 6)),
        }
        f.extend([format!("{:.4}", d.distinct), format!("{:.4}", d.distance), format!("{:.4}", d.spread)]);
    }
    f.push(format!("{:.3}", s.seconds));
    crate::report::csv_record(&f, false)
}

/// Parse the rows of a `generations.csv` (after its header) of either method.
pub fn parse_csv(text: &str, path: &Path) -> Result<Vec<GenerationStats>> {
    let cols = match text.lines().next() {
        Some(CSV_HEADER) => 9,
        Some(CSV_HEADER_COEVOLUTION) => 18,
        _ => bail!(
            "{}: not a generations.csv (the first line must be {CSV_HEADER:?} or {CSV_HEADER_COEVOLUTION:?})",
            path.display()
        ),
    };
    crate::report::csv_rows(text, path)?
        .into_iter()
        .map(|(line, f)| {
            let bad = || anyhow::anyhow!("{}:{line}: malformed row {:?}", path.display(), f.join(","));
            if f.len() != cols {
                return Err(bad());
            }
            let num = |k: usize| f[k].parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(bad);
            let int = |k: usize| f[k].parse::<u32>().map_err(|_| bad());
            let (diversity, progress) = if cols == 18 {
                let d =
                    crate::evolve::diversity::Diversity { distinct: num(14)?, distance: num(15)?, spread: num(16)? };
                let p = if f[8].is_empty() {
                    None
                } else {
                    Some(crate::evolve::Progress {
                        kb: [int(8)?, int(9)?, int(10)?],
                        past: [int(11)?, int(12)?, int(13)?],
                    })
                };
                (Some(d), p)
            } else {
                (None, None)
            };
            Ok(GenerationStats {
                generation: int(0)?,
                world: f[1].to_string(),
                best: num(2)?,
                mean: num(3)?,
                worst: num(4)?,
                wins: int(5)?,
                draws: int(6)?,
                games: int(7)?,
                seconds: num(cols - 1)?,
                robot_steps: 0,
                graduated: false,
                diversity,
                progress,
            })
        })
        .collect()
}

struct Paths {
    csv: PathBuf,
    checkpoint: PathBuf,
    best: PathBuf,
    config: PathBuf,
    summary: PathBuf,
    champion: PathBuf,
    hall: PathBuf,
}

impl Paths {
    fn new(dir: &Path) -> Paths {
        Paths {
            csv: dir.join("generations.csv"),
            checkpoint: dir.join("checkpoint.json"),
            best: dir.join("best.json"),
            config: dir.join("config.toml"),
            summary: dir.join("run.json"),
            champion: dir.join("champion.json"),
            hall: dir.join("hall.jsonl"),
        }
    }
}

/// Read a run's `hall.jsonl` ([`crate::evolve::hall::parse`] checks every line).
pub fn load_hall(path: &Path, caps: &crate::config::NetConfig) -> Result<Vec<crate::evolve::hall::HallEntry>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("{}: cannot read the hall of fame", path.display()))?;
    crate::evolve::hall::parse(&text, &path.display().to_string(), caps)
}

/// Refuse to restart a run whose recorded config (`config.toml`, if it got as far as writing it)
/// is not `cfg` in anything that changes its course.
fn same_run_config(path: &Path, cfg: &Config) -> Result<()> {
    if !path.is_file() {
        return Ok(());
    }
    let then = Config::read_run(path).map_err(|e| anyhow::anyhow!("{}: not a ctf-evo config: {e}", path.display()))?;
    let diffs = checkpoint::run_differences(&then, cfg);
    if !diffs.is_empty() {
        bail!(
            "{}: the run (stopped before its first checkpoint) had another config, so starting it over would not continue it:\n  {}",
            path.display(),
            diffs.join("\n  ")
        );
    }
    Ok(())
}

/// How [`RunDir::open`] treats a directory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Open {
    /// A new run; an existing one is an error.
    New,
    /// Continue the run from its checkpoint; none is an error.
    Resume,
    /// Continue the run if there is one, else start it (a sweep's cells).
    ResumeOrNew,
}

/// One run directory and the evolution it records.
pub struct RunDir {
    pub dir: PathBuf,
    /// Held from [`RunDir::open`] to the drop: one writer at a time.
    _lock: DirLock,
    p: Paths,
    pub evolution: Evolution,
    rows: Vec<GenerationStats>,
    csv: std::fs::File,
    /// The champion of the evolution's current generation, if picked.
    champion: Option<(Champion, Arc<Genome>)>,
}

impl RunDir {
    /// Open `dir` for the run of `cfg`: a fresh evolution, or the checkpointed one (with
    /// `generations.csv` cut back to the checkpoint's generation).
    pub fn open(cfg: &ValidConfig, dir: &Path, how: Open) -> Result<RunDir> {
        let p = Paths::new(dir);
        if how == Open::Resume && !dir.is_dir() {
            bail!("{}: no checkpoint to resume from", p.checkpoint.display());
        }
        // before anything is read: another writer's files are never read half-written, nor mixed
        let lock = DirLock::create(dir)?;
        let worlds = crate::world::training_worlds();
        let resume = match how {
            Open::New => false,
            // a run killed before its first checkpoint left rows but nothing to continue from: it starts
            // over, which gives what it would have (runs are deterministic), if its config is this one
            Open::Resume if !p.checkpoint.exists() && p.csv.exists() => {
                same_run_config(&p.config, cfg)?;
                false
            }
            Open::Resume => true,
            Open::ResumeOrNew => p.checkpoint.exists(),
        };
        let (e, rows) = if resume {
            if !p.checkpoint.exists() {
                bail!("{}: no checkpoint to resume from", p.checkpoint.display());
            }
            let text = std::fs::read_to_string(&p.checkpoint)
                .with_context(|| format!("{}: cannot read checkpoint", p.checkpoint.display()))?;
            let e = checkpoint::from_json(&text, cfg, worlds)
                .map_err(|e| anyhow::anyhow!("{}: {e:#}", p.checkpoint.display()))?;
            let text = std::fs::read_to_string(&p.csv).with_context(|| format!("{}: cannot read", p.csv.display()))?;
            let mut rows = parse_csv(&text, &p.csv)?;
            if rows.len() < e.generation as usize
                || rows.iter().take(e.generation as usize).enumerate().any(|(i, r)| r.generation != i as u32 + 1)
            {
                bail!(
                    "{}: holds {} rows but the checkpoint is at generation {}: the files do not belong together",
                    p.csv.display(),
                    rows.len(),
                    e.generation
                );
            }
            rows.truncate(e.generation as usize);
            // drop the rows of generations played after the checkpoint: they will be played again
            if !text.starts_with(csv_header(cfg.evolve.method)) {
                bail!(
                    "{}: its columns are not those of method = {:?}: the files do not belong together",
                    p.csv.display(),
                    cfg.evolve.method.name()
                );
            }
            let mut kept = String::from(csv_header(cfg.evolve.method));
            kept.push('\n');
            for line in text.lines().skip(1).take(e.generation as usize) {
                kept.push_str(line);
                kept.push('\n');
            }
            write_atomic(&p.csv, kept.as_bytes())?;
            (e, rows)
        } else {
            // a sweep cell killed before its first checkpoint left rows that cannot be continued
            if how == Open::New && (p.checkpoint.exists() || p.csv.exists()) {
                bail!("{} already holds a run: continue it with --resume, or choose another --out", dir.display());
            }
            let e = Evolution::new(cfg, worlds)?;
            std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
            write_atomic(&p.csv, format!("{}\n", csv_header(cfg.evolve.method)).as_bytes())?;
            (e, Vec::new())
        };
        // a resumed run's config.toml (its new target of generations) is written with its next
        // checkpoint, so that a run that fails before then leaves every file as it was
        if !resume {
            write_atomic(&p.config, toml::to_string(cfg)?.as_bytes())?;
        }
        let champion = if resume { load_champion(&p, &e)? } else { None };
        let csv = std::fs::OpenOptions::new()
            .append(true)
            .open(&p.csv)
            .with_context(|| format!("{}: cannot append", p.csv.display()))?;
        Ok(RunDir { dir: dir.to_path_buf(), _lock: lock, p, evolution: e, rows, csv, champion })
    }

    pub fn finished(&self) -> bool {
        self.evolution.generation >= self.evolution.cfg.evolve.generations
    }

    /// Append a generation's row (flushed), and checkpoint when one is due.
    pub fn record(&mut self, s: GenerationStats, backend: &str) -> Result<()> {
        writeln!(self.csv, "{}", csv_row(&s))
            .and_then(|_| self.csv.flush())
            .with_context(|| format!("{}: cannot append", self.p.csv.display()))?;
        self.rows.push(s);
        if self.evolution.generation.is_multiple_of(self.evolution.cfg.evolve.checkpoint_every) {
            self.write_outputs(backend)?;
        }
        Ok(())
    }

    /// Write every output of the run as it stands: checkpoint, config, best genome, hall, training
    /// panels, summary and champion.
    pub fn write_outputs(&self, backend: &str) -> Result<()> {
        let (e, p, dir) = (&self.evolution, &self.p, &self.dir);
        write_atomic(&p.checkpoint, checkpoint::to_json(e)?.as_bytes())?;
        write_atomic(&p.config, toml::to_string(&e.cfg)?.as_bytes())?;
        if let Some(b) = &e.best {
            b.genome.save(&p.best)?;
        }
        write_atomic(&p.hall, crate::evolve::hall::to_jsonl(&e.hall).as_bytes())?;
        let names: Vec<String> = e.worlds.iter().map(|w| w.name.clone()).collect();
        let title = format!(
            "{} evolution, seed {}, population {}",
            e.cfg.evolve.mode.name(),
            e.cfg.evolve.seed,
            e.population.len()
        );
        let svg = crate::plot::training_svg(&title, &self.rows, &names);
        write_picture(&dir.join("training.svg"), &svg)?;
        write_picture(&dir.join("training.png"), &svg)?;
        let summary = serde_json::json!({
            "method": e.cfg.evolve.method.name(), "mode": e.cfg.evolve.mode.name(), "seed": e.cfg.evolve.seed, "population": e.population.len(),
            "generations": e.generation, "backend": backend,
            "best": e.best.as_ref().map(|b| serde_json::json!({"fitness": b.fitness, "generation": b.generation, "world": e.worlds[b.world].name})),
            "first_win_win": e.first_win_win, "graduations": e.graduations,
            "current_world": e.worlds[e.world].name,
            "champion": self.champion.as_ref().map(|c| &c.0),
            "champion_rule": champion_rule(&e.cfg),
        });
        // a champion of an earlier generation (a finished run continued) is not this run's any more
        match &self.champion {
            Some((c, g)) if c.generation == e.generation => g.save(&p.champion)?,
            _ if p.champion.exists() => std::fs::remove_file(&p.champion)
                .with_context(|| format!("{}: cannot remove the stale champion", p.champion.display()))?,
            _ => {}
        }
        write_atomic(&p.summary, serde_json::to_string_pretty(&summary)?.as_bytes())
    }

    /// The champion of the evolution's current generation, if picked.
    pub fn champion(&self) -> Option<&(Champion, Arc<Genome>)> {
        self.champion.as_ref()
    }

    /// Record the champion of the evolution's current generation (written with the next outputs).
    pub fn set_champion(&mut self, champion: Option<(Champion, Arc<Genome>)>) {
        self.champion = champion;
    }
}

/// The champion recorded in `run.json` with its `champion.json`, if both belong to the checkpoint's
/// generation (a champion of an earlier generation is dropped and picked again at the end).
fn load_champion(p: &Paths, e: &Evolution) -> Result<Option<(Champion, Arc<Genome>)>> {
    let Ok(text) = std::fs::read_to_string(&p.summary) else { return Ok(None) };
    let v: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{}: not a run summary", p.summary.display()))?;
    let Some(c) = v.get("champion").filter(|c| !c.is_null()) else { return Ok(None) };
    let c: Champion = serde_json::from_value(c.clone())
        .with_context(|| format!("{}: malformed champion record", p.summary.display()))?;
    if c.generation != e.generation || !p.champion.exists() {
        return Ok(None);
    }
    let g = Genome::load(&p.champion, &e.cfg.net)?;
    Ok(Some((c, Arc::new(g))))
}
