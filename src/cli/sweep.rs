//! `ctf sweep`: every cell of seeds × modes × populations × team sizes at once, shards and merge.

use super::common::{Common, INTERRUPT};
use anyhow::{bail, Context, Result};
use clap::Args;
use ctf_evo::report;
use std::path::PathBuf;

#[derive(Args)]
pub struct SweepArgs {
    /// A sweep file: a config file with a [sweep] table of axes (see docs/SWEEPS.md).
    file: Option<PathBuf>,
    /// Seeds: a list (1,2,5) or an inclusive range (1..8); overrides the file.
    #[arg(long)]
    seeds: Option<String>,
    /// Modes, comma-separated (incremental,all-in-one); overrides the file.
    #[arg(long, value_delimiter = ',')]
    mode: Option<Vec<String>>,
    /// Population sizes, comma-separated (40,400,4000); overrides the file.
    #[arg(long, value_delimiter = ',')]
    pop: Option<Vec<u32>>,
    /// Team sizes, comma-separated (1,3); overrides the file and --team-size.
    #[arg(long, value_delimiter = ',')]
    team_sizes: Option<Vec<u32>>,
    /// Generations of every cell.
    #[arg(long)]
    generations: Option<u32>,
    /// Games of each cell's champion (or best genome) against kb at the end (0: none).
    #[arg(long)]
    tournament_games: Option<u32>,
    /// Sweep directory (default runs/sweep).
    #[arg(long, default_value = "runs/sweep")]
    out: PathBuf,
    /// Continue the sweep in --out where it stopped, cell by cell.
    #[arg(long)]
    resume: bool,
    /// Run only shard K of N (1-based): cells K, K+N, K+2N, …
    #[arg(long)]
    shard: Option<String>,
    /// Join the summaries of these shard directories into --out instead of running anything.
    #[arg(long, num_args = 1..)]
    merge: Option<Vec<PathBuf>>,
    /// Print the cells and exit.
    #[arg(long)]
    list: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    common: Common,
}

pub fn cmd_sweep(a: SweepArgs) -> Result<()> {
    use ctf_evo::sweep;
    if let Some(dirs) = &a.merge {
        let (m, rows, missing) = sweep::merge(dirs)?;
        let _lock = ctf_evo::lock::DirLock::create(&a.out)?;
        report::write_atomic(&a.out.join("sweep.json"), serde_json::to_string_pretty(&m)?.as_bytes())?;
        let games = rows.first().map_or(0, |r| r.kb_games);
        sweep::write_summary(
            &a.out,
            &rows,
            &format!("Sweep (merged): each cell's champion against kb, {games} games"),
        )?;
        println!("merged {} cells from {} shards into {}", rows.len(), dirs.len(), a.out.join("summary.csv").display());
        if !missing.is_empty() {
            bail!("{} cells of the sweep are in none of the shards: {}", missing.len(), missing.join(", "));
        }
        return Ok(());
    }
    let (mut axes, mut base) = match &a.file {
        Some(f) => sweep::load(f)?,
        None => (sweep::Axes::default(), a.common.config()?.into_inner()),
    };
    if a.file.is_some() && a.common.config.is_some() {
        bail!("give either a sweep file or --config, not both (the sweep file holds the base config)");
    }
    if let Some(m) = a.common.max_steps {
        base.game.max_steps = m;
    }
    if let Some(s) = &a.seeds {
        axes.seeds = sweep::Seeds::List(sweep::parse_seeds(s)?);
    }
    if let Some(m) = &a.mode {
        axes.modes = m.clone();
    }
    if let Some(p) = &a.pop {
        axes.populations = p.clone();
    }
    if let Some(k) = a.team_sizes.clone().or(a.common.team_size.map(|k| vec![k])) {
        axes.team_sizes = k;
    }
    if let Some(g) = a.generations {
        axes.generations = g;
    }
    if let Some(t) = a.tournament_games {
        axes.tournament_games = t;
    }
    let sw = sweep::Sweep { axes, base };
    let cells = sw.cells().context("invalid sweep")?;
    let shard = a.shard.as_deref().map(sweep::Shard::parse).transpose()?;
    if a.list {
        for c in cells.iter().filter(|c| shard.is_none_or(|s| s.keeps(c.index))) {
            println!("{}", c.name);
        }
        return Ok(());
    }
    let backend = a.common.backend()?;
    ctrlc::set_handler(|| INTERRUPT.store(true, std::sync::atomic::Ordering::SeqCst))
        .context("cannot install the Ctrl-C handler")?;
    let o = sweep::run(&sw, shard, &a.out, a.resume, !a.quiet, &INTERRUPT, backend.as_ref())?;
    let rate = o.robot_steps as f64 / o.seconds.max(1e-9);
    println!(
        "{}: {:.1} s, {:.2} M robot-steps/s, host share {:.1}%",
        a.out.display(),
        o.seconds,
        rate / 1e6,
        100.0 * o.host_seconds / o.seconds.max(1e-9)
    );
    if o.interrupted {
        eprintln!(
            "interrupted: every cell checkpointed; continue with `ctf sweep --resume --out {}` (and the same options)",
            a.out.display()
        );
        std::process::exit(130);
    }
    println!(
        "{:<28} {:>10} {:>10} {:>8} {:>6} {:>14}",
        "cell", "final best", "best ever", "1st w-w", "grads", "vs kb W-L-D"
    );
    for r in &o.rows {
        println!(
            "{:<28} {:>10.3} {:>10.3} {:>8} {:>6} {:>14}",
            r.cell,
            r.final_best,
            r.best_ever,
            r.first_win_win.map_or("-".into(), |g| g.to_string()),
            r.graduations,
            format!("{}-{}-{}", r.kb_wins, r.kb_losses, r.kb_draws)
        );
    }
    println!("summary written to {} and summary.png", a.out.join("summary.csv").display());
    Ok(())
}
