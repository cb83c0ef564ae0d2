//! `ctf tournament`: controllers against an opponent on a fixed set of starts, with 95 % intervals,
//! the Figure 6 chart and, in JSON, what each controller does.

use super::common::{Common, TOURNAMENT_SEED};
use super::render::ReplayArgs;
use anyhow::{bail, Result};
use clap::Args;
use ctf_evo::behaviour::{Behaviour, Measures};
use ctf_evo::{eval, player, report, world};
use std::path::PathBuf;

#[derive(Args)]
pub struct TournamentArgs {
    /// Controllers to evaluate: kb, idle, oracle, random:SEED or genome files (e.g. runs/incremental-1/best.json).
    #[arg(long, num_args = 1.., required = true)]
    pub controller: Vec<String>,
    /// The opponent.
    #[arg(long, default_value = "kb")]
    pub vs: String,
    /// Games per controller (at most 4294967295); any number plays in batches of bounded memory.
    #[arg(long, default_value_t = 240)]
    pub games: u64,
    /// The tournament world (default: the evaluation world).
    #[arg(long, default_value = "eval")]
    pub world: String,
    /// Seed of the fixed set of starts.
    #[arg(long, default_value_t = TOURNAMENT_SEED)]
    pub seed: u64,
    #[arg(long)]
    pub json: bool,
    /// Print what each controller's team and robots do (as `--json` reports it), replayed on the CPU.
    #[arg(long)]
    pub behaviour: bool,
    /// Write the Figure 6 chart, .svg or .png.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    // `--replay-games` numbers the games of every controller in turn: controller c's game i is
    // c × games + i (the controller plays red in its even games)
    #[command(flatten)]
    pub replay: ReplayArgs,
    #[command(flatten)]
    pub common: Common,
}

pub fn cmd_tournament(a: TournamentArgs) -> Result<()> {
    let cfg = a.common.config()?;
    if a.games == 0 {
        bail!("--games must be at least 1");
    }
    if a.games > u32::MAX as u64 {
        bail!("--games {}: a tournament counts at most {} games a controller", a.games, u32::MAX);
    }
    let w = world::resolve(&a.world)?;
    let opponent = player::parse(&a.vs, &cfg.net)?;
    let controllers =
        a.controller.iter().map(|c| Ok((c.clone(), player::parse(c, &cfg.net)?))).collect::<Result<Vec<_>>>()?;
    // played in batches of bounded memory, however many games are asked for
    let k = cfg.game.team_size;
    let state = controllers.iter().map(|c| c.1.memory_state(k, &w)).max().unwrap_or(0) + opponent.memory_state(k, &w);
    let chunk = super::common::chunk_games(ctf_evo::memory::chunk_games(cfg.game.team_size, state))?;
    let total = a.games * controllers.len() as u64;
    a.replay.check(&cfg, total)?;
    let backend = a.common.backend()?;
    let bar = games_bar(total, chunk);
    let records = eval::tournament_in_chunks(
        &cfg,
        &w,
        &controllers,
        &opponent,
        a.games,
        a.seed,
        backend.as_ref(),
        chunk,
        &|done| bar.set_position(done),
    )?;
    bar.finish_and_clear();
    let spec = |j| eval::entrant_game(&controllers, &opponent, a.games, a.seed, j);
    if let Some(file) = &a.replay.replay {
        let labels = super::render::entrant_labels(&controllers, &a.vs, a.games);
        let n = a.replay.record(&cfg, &w, total, &spec, &labels)?;
        eprintln!("replay of {n} game(s) written to {}", file.display());
    }
    if let Some(p) = &a.plot {
        let title = format!("{} games against {} in {}", a.games, a.vs, w.name);
        report::write_picture(p, &ctf_evo::plot::tournament_svg(&title, &a.vs, &records))?;
    }
    // what the controllers do, from the same games replayed on the CPU (outside the hashed state) in
    // the same batches as the games were played
    let mut behaviour = Vec::new();
    if a.json || a.behaviour {
        let mut measures = Measures::new(controllers.len());
        let bar = games_bar(total, chunk);
        for start in (0..total).step_by(chunk as usize) {
            let games = start..(start + chunk).min(total);
            let specs: Vec<_> = games.clone().map(spec).collect();
            let team_of: Vec<usize> = games.clone().map(|j| ((j % a.games) % 2) as usize).collect();
            let group: Vec<usize> = games.clone().map(|j| (j / a.games) as usize).collect();
            measures.add(&cfg, std::slice::from_ref(&w), &specs, &team_of, &group)?;
            bar.set_position(games.end);
        }
        bar.finish_and_clear();
        behaviour = measures.finish();
    }
    if a.json {
        let records: Vec<serde_json::Value> = records
            .iter()
            .zip(&behaviour)
            .map(|(r, (mine, theirs))| {
                let mut v = serde_json::to_value(r).expect("records serialise");
                v["behaviour"] = serde_json::to_value(mine).expect("serialises");
                v["opponent_behaviour"] = serde_json::to_value(theirs).expect("serialises");
                v
            })
            .collect();
        let out = serde_json::json!({
            "world": w.name, "games": a.games, "seed": a.seed, "opponent": a.vs, "backend": backend.name(),
            "records": records, "config": cfg,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "{} games per controller against {} in {} (seed {}), backend {}",
            a.games,
            a.vs,
            w.name,
            a.seed,
            backend.name()
        );
        println!("{:<36} {:>18} {:>18} {:>18}", "controller", "wins [95% CI]", "losses [95% CI]", "draws [95% CI]");
        let cell = |k: u32, ci: (f64, f64)| format!("{k:>3} [{:>3.0}%–{:>3.0}%]", ci.0 * 100.0, ci.1 * 100.0);
        for r in &records {
            println!(
                "{:<36} {:>18} {:>18} {:>18}",
                r.label,
                cell(r.wins, r.wins_ci),
                cell(r.losses, r.losses_ci),
                cell(r.draws, r.draws_ci)
            );
        }
        for (r, (mine, theirs)) in records.iter().zip(&behaviour) {
            print_behaviour(&r.label, &a.vs, mine, theirs);
        }
        if let Some(p) = &a.plot {
            println!("chart written to {}", p.display());
        }
    }
    Ok(())
}

/// The `--behaviour` table of one controller: its team beside its opponent's, then each team's robots
/// by rank (rank 0 spends the most steps near its own goal).
fn print_behaviour(label: &str, opponent: &str, mine: &Behaviour, theirs: &Behaviour) {
    let pct = |x: f64| format!("{:.1} %", 100.0 * x);
    let median = |b: &Behaviour| b.capture_steps.get(2).map_or("-".to_string(), |s| s.to_string());
    println!();
    println!("{:<44} {:>14} {:>14}", format!("behaviour of {label}"), "controller", opponent);
    let both = |f: &dyn Fn(&Behaviour) -> String| (f(mine), f(theirs));
    let rows = [
        ("share of games in which the team captures", both(&|b| pct(b.capture_share))),
        ("median capture step", both(&median)),
        ("path length of a robot per game (units)", both(&|b| format!("{:.1}", b.path_length))),
        ("straightness (start-to-end / path)", both(&|b| format!("{:.2}", b.straightness))),
        ("robot-steps near its own goal", both(&|b| pct(b.near_own_goal))),
        ("steps a game touching an opponent", both(&|b| format!("{:.0}", b.contact_steps))),
    ];
    for (name, (x, y)) in rows {
        println!("  {name:<42} {x:>14} {y:>14}");
    }
    println!(
        "  {:<16} {:>6} {:>12} {:>14} {:>7} {:>6} {:>12} {:>11}",
        "robot", "rank", "near own goal", "opponent half", "stuck", "path", "sees goal", "first sight"
    );
    for (who, b) in [("controller", mine), (opponent, theirs)] {
        for (rank, r) in b.robots.iter().enumerate() {
            println!(
                "  {who:<16} {rank:>6} {:>12} {:>14} {:>7} {:>6.1} {:>12} {:>11.0}",
                pct(r.near_own_goal),
                pct(r.opponent_half),
                pct(r.stuck),
                r.path_length,
                pct(r.sighted_goal),
                r.first_sight
            );
        }
    }
}

/// A bar (on stderr, so beside `--json` too) over the games of a tournament played in more than one
/// batch; hidden for one batch.
fn games_bar(total: u64, chunk: u64) -> indicatif::ProgressBar {
    if total <= chunk {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} games [{elapsed}<{eta}]")
            .expect("valid template"),
    );
    bar
}
