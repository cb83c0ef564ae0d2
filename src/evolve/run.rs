//! The generation loop of `ctf evolve` and of a sweep's cells: each run's evolution advanced
//! generation by generation, the games of all in shared batches ([`step_together`]), one progress
//! bar, the progress panel and the champion at the end; the run directories ([`crate::rundir`])
//! record what it gives.

use crate::backend::Backend;
use crate::config::{ChampionRule, Method, ValidConfig};
use crate::evolve::champion::{champion_rule, pick_champion, Champion};
use crate::evolve::{Evolution, GenerationStats, Pairing};
use crate::game::{Batch, GameSpec, Outcome};
use crate::net::Genome;
use crate::rundir::{Open, RunDir};
use crate::world::World;
use anyhow::Result;
use rayon::prelude::*;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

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
    /// Of `seconds`, the time spent outside the backend: batches, scoring, selection, mutation, files.
    pub host_seconds: f64,
    /// The fittest genome so far.
    pub best: Option<Arc<Genome>>,
    /// The validation tournament's pick at the end of the run (none when `evolve.champion_games` is 0
    /// or the run did not finish).
    pub champion: Option<(Champion, Arc<Genome>)>,
}

/// Pick the champion of a finished run unless it is already picked for this generation.
fn crown(d: &mut RunDir, backend: &dyn Backend) -> Result<()> {
    let e = &d.evolution;
    if d.finished() && d.champion().is_none_or(|c| c.0.generation != e.generation) {
        let champion = match champion_rule(&e.cfg) {
            ChampionRule::Kb => pick_champion(e, backend)?,
            ChampionRule::Panel => crate::evolve::panel::pick_champion(e, backend)?,
            ChampionRule::None => None,
        };
        d.set_champion(champion);
    }
    Ok(())
}

/// Where the time of [`step_together`] went: building batches and scoring, selecting and mutating on
/// the host, and playing the games on the backend.
#[derive(Debug, Clone, Copy, Default)]
pub struct StepTiming {
    pub host_s: f64,
    pub play_s: f64,
}

/// Play the next generation of several evolutions in shared batches — one per game configuration, so
/// a GPU plays all their games in the same dispatches — and advance each. Every evolution gets exactly
/// the games and results it would get alone (a game's result does not depend on its batch).
pub fn step_together(evos: &mut [&mut Evolution], backend: &dyn Backend) -> Result<(Vec<GenerationStats>, StepTiming)> {
    let t0 = Instant::now();
    let games: Vec<Pairing> = evos.par_iter().map(|e| e.pairing()).collect();
    let mut outcomes: Vec<Vec<Outcome>> = vec![Vec::new(); evos.len()];
    // evolutions that play the same game (team size, rules, sensing, network caps) share a batch
    let key =
        |e: &Evolution| serde_json::to_string(&(&e.cfg.game, &e.cfg.sense, &e.cfg.net)).expect("configs serialize");
    let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
    for (i, e) in evos.iter().enumerate() {
        let k = key(e);
        match groups.iter_mut().find(|g| g.0 == k) {
            Some(g) => g.1.push(i),
            None => groups.push((k, vec![i])),
        }
    }
    let mut timing = StepTiming::default();
    for (_, members) in &groups {
        let mut worlds: Vec<World> = Vec::new();
        let mut specs: Vec<GameSpec> = Vec::new();
        let mut ranges = Vec::new();
        for &i in members {
            let map: Vec<usize> = evos[i]
                .stage_worlds()
                .iter()
                .map(|w| match worlds.iter().position(|x| x.name == w.name) {
                    Some(j) => j,
                    None => {
                        worlds.push(w.clone());
                        worlds.len() - 1
                    }
                })
                .collect();
            let start = specs.len();
            specs.extend(games[i].0.iter().map(|s| GameSpec { world: map[s.world], ..s.clone() }));
            ranges.push((i, start..specs.len()));
        }
        let batch = Batch::new(&evos[members[0]].cfg, &worlds, &specs)?;
        let t_play = Instant::now();
        let out = backend.play_outcomes(batch)?;
        timing.play_s += t_play.elapsed().as_secs_f64();
        for (i, r) in ranges {
            outcomes[i] = out[r].to_vec();
        }
    }
    let stats = evos
        .par_iter_mut()
        .zip(games.par_iter())
        .zip(outcomes.par_iter())
        .map(|((e, (specs, who)), out)| {
            let ev = e.score(specs, who, out);
            e.advance(ev, t0)
        })
        .collect();
    timing.host_s = t0.elapsed().as_secs_f64() - timing.play_s;
    Ok((stats, timing))
}

/// Run (or resume) an evolution in `opts.out` until `cfg.evolve.generations` or an interrupt.
pub fn run(cfg: &ValidConfig, opts: &RunOptions, backend: &dyn Backend) -> Result<RunSummary> {
    let dir = RunDir::open(cfg, &opts.out, if opts.resume { Open::Resume } else { Open::New })?;
    Ok(run_together(vec![dir], opts.progress, opts.interrupt, backend)?.remove(0))
}

/// Advance several runs generation by generation, all their games of a generation in shared batches
/// ([`step_together`]), until each reaches its generations or an interrupt; one progress bar for all.
/// Each run's files are exactly what it would write alone.
pub fn run_together(
    mut dirs: Vec<RunDir>,
    progress: bool,
    interrupt: &AtomicBool,
    backend: &dyn Backend,
) -> Result<Vec<RunSummary>> {
    let total: u64 = dirs.iter().map(|d| d.evolution.cfg.evolve.generations as u64).sum();
    let done: u64 = dirs.iter().map(|d| d.evolution.generation as u64).sum();
    let bar = if progress { indicatif::ProgressBar::new(total) } else { indicatif::ProgressBar::hidden() };
    let template = if dirs.len() == 1 {
        "{bar:30} gen {pos}/{len} {msg} [{elapsed}<{eta}]"
    } else {
        "{bar:30} cell-generations {pos}/{len} {msg} [{elapsed}<{eta}]"
    };
    bar.set_style(indicatif::ProgressStyle::with_template(template).expect("valid template"));
    bar.set_position(done);
    let t0 = Instant::now();
    let name = backend.name();
    let (mut robot_steps, mut host_s) = (vec![0u64; dirs.len()], 0.0);
    let mut interrupted = false;
    loop {
        if interrupt.load(Ordering::SeqCst) {
            interrupted = dirs.iter().any(|d| !d.finished());
            break;
        }
        let active: Vec<usize> = (0..dirs.len()).filter(|&i| !dirs[i].finished()).collect();
        if active.is_empty() {
            break;
        }
        let mut evos: Vec<&mut Evolution> =
            dirs.iter_mut().filter(|d| !d.finished()).map(|d| &mut d.evolution).collect();
        let (stats, timing) = step_together(&mut evos, backend)?;
        let t_files = Instant::now();
        let games: u32 = stats.iter().map(|s| s.games).sum();
        if let [s] = stats.as_slice() {
            bar.set_message(format!(
                "{} best {:.2} wins {}/{} {:.0} games/s",
                s.world,
                s.best,
                s.wins,
                s.games,
                s.games as f64 / s.seconds.max(1e-9)
            ));
        } else {
            let wins: u32 = stats.iter().map(|s| s.wins).sum();
            let best = stats.iter().map(|s| s.best).fold(f64::NEG_INFINITY, f64::max);
            bar.set_message(format!(
                "{} cells running, best {best:.2}, wins {wins}/{games}, {:.0} games/s, host {:.0}%",
                active.len(),
                games as f64 / (timing.host_s + timing.play_s).max(1e-9),
                100.0 * timing.host_s / (timing.host_s + timing.play_s).max(1e-9)
            ));
        }
        for (&i, mut s) in active.iter().zip(stats) {
            robot_steps[i] += s.robot_steps;
            let e = &dirs[i].evolution;
            let every = e.cfg.coevolution.progress_every;
            if e.cfg.evolve.method == Method::Coevolution && every > 0 && e.generation.is_multiple_of(every) {
                s.progress = crate::evolve::panel::progress(e, backend)?;
            }
            dirs[i].record(s, &name)?;
        }
        bar.inc(active.len() as u64);
        host_s += timing.host_s + t_files.elapsed().as_secs_f64();
    }
    bar.finish_and_clear();
    for d in dirs.iter_mut() {
        crown(d, backend)?;
        d.write_outputs(&name)?;
    }
    let seconds = t0.elapsed().as_secs_f64();
    Ok(dirs
        .iter()
        .zip(robot_steps)
        .map(|(d, robot_steps)| {
            let e = &d.evolution;
            RunSummary {
                generations: e.generation,
                interrupted,
                best_fitness: e.best.as_ref().map(|b| b.fitness),
                first_win_win: e.first_win_win,
                graduations: e.graduations,
                robot_steps,
                seconds,
                host_seconds: host_s,
                best: e.best.as_ref().map(|b| b.genome.clone()),
                champion: d.champion().cloned(),
            }
        })
        .collect())
}
