//! `ctf evolve`: a run of the evolution into its run directory, interrupted by Ctrl-C at a
//! generation's end and resumed from the checkpoint.

use super::common::{Common, INTERRUPT, TOURNAMENT_SEED};
use super::render::ReplayArgs;
use anyhow::{Context, Result};
use clap::Args;
use ctf_evo::config::Config;
use ctf_evo::{player, world};
use std::path::PathBuf;

#[derive(Args)]
pub struct EvolveArgs {
    /// incremental (worlds 01 → 07, cycling) or all-in-one (world 07 only); default from the config.
    #[arg(long)]
    pub mode: Option<String>,
    /// coevolution (the default: several peers, hall-of-fame opponents, fitness sharing, a champion
    /// chosen without kb) or paper (the paper's pipeline, the baseline); default from the config.
    #[arg(long)]
    pub method: Option<String>,
    /// Population size (even, at least 4).
    #[arg(long)]
    pub pop: Option<u32>,
    #[arg(long)]
    pub generations: Option<u32>,
    #[arg(long)]
    pub seed: Option<u64>,
    /// Run directory (default runs/<mode>-<seed>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Continue the run in --out from its checkpoint.
    #[arg(long)]
    pub resume: bool,
    /// Checkpoint every N generations.
    #[arg(long)]
    pub checkpoint_every: Option<u32>,
    /// Validation games per candidate against kb in world 07 that pick champion.json at the end (0: none).
    #[arg(long)]
    pub champion_games: Option<u32>,
    /// At the end, record the run's champion (champion.json, else best.json) in N games against kb
    /// in the evaluation world, the first N of `ctf tournament`'s, to OUT/champion-games.json (for
    /// watching only: nothing of the run depends on them).
    #[arg(long, default_value_t = 0)]
    pub replay_champion: usize,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    #[command(flatten)]
    pub common: Common,
}

pub fn cmd_evolve(a: EvolveArgs) -> Result<bool> {
    // the command line's values, over the config they are given on
    let flags = |cfg: &mut Config| -> Result<()> {
        if let Some(m) = &a.mode {
            cfg.evolve.mode = ctf_evo::config::Mode::parse(m)?;
        }
        if let Some(m) = &a.method {
            cfg.evolve.method = ctf_evo::config::Method::parse(m)?;
        }
        if let Some(p) = a.pop {
            cfg.evolve.population = p;
        }
        if let Some(g) = a.generations {
            cfg.evolve.generations = g;
        }
        if let Some(s) = a.seed {
            cfg.evolve.seed = s;
        }
        if let Some(c) = a.checkpoint_every {
            cfg.evolve.checkpoint_every = c;
        }
        if let Some(c) = a.champion_games {
            cfg.evolve.champion_games = c;
        }
        Ok(())
    };
    let cfg = a.common.config_with(flags)?;
    let out =
        a.out.clone().unwrap_or_else(|| PathBuf::from(format!("runs/{}-{}", cfg.evolve.mode.name(), cfg.evolve.seed)));
    // --resume continues the run's own config (its config.toml) unless --config names another: only
    // what the command line gives changes, and the checkpoint refuses what may not
    let own = out.join("config.toml");
    let cfg = if a.resume && a.common.config.is_none() && own.is_file() {
        a.common.config_over_run(&own, flags)?
    } else {
        cfg
    };
    let champion_replay = ReplayArgs {
        replay: Some(out.join("champion-games.json")),
        replay_games: "all".into(),
        replay_readings: false,
    };
    if a.replay_champion > 0 {
        champion_replay.check(&cfg, a.replay_champion as u64)?;
    }
    let backend = a.common.backend()?;
    // held to the end, the champion's recorded games included (the run directory shares it); a
    // --resume of no directory is refused by the run directory, which makes none
    let _lock = if a.resume && !out.is_dir() { None } else { Some(ctf_evo::lock::DirLock::create(&out)?) };
    ctrlc::set_handler(|| INTERRUPT.store(true, std::sync::atomic::Ordering::SeqCst))
        .context("cannot install the Ctrl-C handler")?;
    let opts = ctf_evo::evolve::run::RunOptions {
        out: out.clone(),
        resume: a.resume,
        progress: !a.quiet,
        interrupt: &INTERRUPT,
    };
    let s = ctf_evo::evolve::run::run(&cfg, &opts, backend.as_ref())?;
    let rate = s.robot_steps as f64 / s.seconds.max(1e-9);
    println!(
        "{} generation {} of {} in {:.1} s ({:.2} M robot-steps/s); best fitness {}; first win-win {}; {} graduations",
        out.display(),
        s.generations,
        cfg.evolve.generations,
        s.seconds,
        rate / 1e6,
        s.best_fitness.map_or("-".into(), |f| format!("{f}")),
        s.first_win_win.map_or("none".into(), |g| format!("at generation {g}")),
        s.graduations
    );
    if let Some((c, _)) = &s.champion {
        println!(
            "champion ({}): {} wins, {} losses, {} draws in {} validation games against {} in {} -> {}",
            c.candidate,
            c.wins,
            c.losses,
            c.draws,
            c.games,
            c.against,
            c.world,
            out.join("champion.json").display()
        );
    }
    if a.replay_champion > 0 && !s.interrupted {
        let file = ["champion.json", "best.json"].map(|f| out.join(f)).into_iter().find(|p| p.exists());
        let file = file.with_context(|| format!("{}: no champion.json or best.json to replay", out.display()))?;
        let champion = player::parse(&file.to_string_lossy(), &cfg.net)?;
        let w = world::evaluation_world();
        let name = file.file_name().map_or_else(String::new, |n| n.to_string_lossy().into_owned());
        let (entrants, kb) = ([(name, champion)], ("kb".to_string(), ctf_evo::game::Controller::Kb));
        let games = a.replay_champion as u64;
        let spec = |i| ctf_evo::eval::entrant_game(&entrants, &kb.1, games, TOURNAMENT_SEED, i);
        let labels = super::render::entrant_labels(&entrants, &kb.0, games);
        let n = champion_replay.record(&cfg, &w, games, &spec, &labels)?;
        println!("{n} of its games against kb in {} -> {}", w.name, out.join("champion-games.json").display());
    }
    if s.interrupted {
        eprintln!(
            "interrupted: checkpoint written; continue with `ctf evolve --resume --out {}` (and the same options)",
            out.display()
        );
        std::process::exit(130);
    }
    Ok(true)
}
