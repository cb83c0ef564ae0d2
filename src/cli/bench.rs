//! `ctf bench`: robot-steps per second of one or several backends against batch size.

use super::common::median;
use super::common::Common;
use anyhow::{bail, Result};
use clap::Args;
use ctf_evo::report;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct BenchArgs {
    /// Games per batch; a list (1,64,4096) measures each size in turn.
    #[arg(long, value_delimiter = ',', default_value = "1000")]
    games: Vec<usize>,
    /// Connections per random network.
    #[arg(long, default_value_t = 50)]
    connections: usize,
    /// Timed repetitions; the median is reported.
    #[arg(long, default_value_t = 3)]
    repeats: usize,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[arg(long)]
    json: bool,
    /// Write every measurement as CSV (backend, games, team size, robot-steps, rates).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Draw robot-steps/s against batch size, one line per backend (.svg or .png).
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Instead, the side-by-side benchmark: neat-python's networks and parry2d's ray casts, by ctf-evo
    /// (one thread, each SIMD path) and by the peers themselves (neat-python in a virtual environment it
    /// makes, parry2d built by cargo), and the ratios. The workloads from this folder (default: this
    /// source tree's benches/peers).
    #[arg(long, num_args = 0..=1, default_missing_value = ctf_evo::bench::peers::PEERS_DIR)]
    peers: Option<PathBuf>,
    /// `--backend` may name several backends here, comma-separated (cpu,gpu), to compare them.
    #[command(flatten)]
    common: Common,
}

#[derive(serde::Serialize)]
struct BenchRun {
    backend: String,
    games: usize,
    robot_steps: u64,
    robot_steps_per_s: f64,
    games_per_s: f64,
    all_robot_steps_per_s: Vec<f64>,
    outcome_hash: String,
}

pub fn cmd_bench(a: BenchArgs) -> Result<()> {
    if let Some(dir) = &a.peers {
        return super::peers::cmd_peers(dir, a.json);
    }
    let cfg = a.common.config()?;
    if a.games.contains(&0) || a.repeats == 0 {
        bail!("--games and --repeats must be at least 1");
    }
    // the largest batch, both sides random networks of 2 hidden neurons (bench::workload)
    let most = a.games.iter().copied().max().unwrap_or(0);
    let state = 2 * (2 + ctf_evo::net::N_OUTPUTS);
    ctf_evo::memory::ensure_games_fit(most as u128, cfg.game.team_size, state, &format!("--games {most}"))?;
    let mut backends = Vec::new();
    for name in a.common.backend.split(',') {
        let c = Common { backend: name.trim().to_string(), ..a.common.clone() };
        backends.push(c.backend()?);
    }
    let bar = indicatif::ProgressBar::new((backends.len() * a.games.len() * a.repeats) as u64);
    bar.set_style(indicatif::ProgressStyle::with_template("bench {bar:30} {pos}/{len} {msg}").unwrap());
    let mut runs = Vec::new();
    for backend in &backends {
        for &games in &a.games {
            bar.set_message(format!("{games} games on {}", backend.name()));
            let (mut rates, mut game_rates, mut robot_steps, mut hash) = (Vec::new(), Vec::new(), 0, String::new());
            for rep in 0..a.repeats {
                let batch = ctf_evo::bench::workload(&cfg, games, a.connections, a.seed)?;
                let per_game = batch.robots_per_game() as u64;
                if rep == 0 {
                    backend.prepare(&batch)?;
                }
                let t0 = Instant::now();
                let outcomes = backend.play_outcomes(batch)?;
                let s = t0.elapsed().as_secs_f64();
                robot_steps = outcomes.iter().map(|o| o.step as u64).sum::<u64>() * per_game;
                rates.push(robot_steps as f64 / s);
                game_rates.push(games as f64 / s);
                hash = format!("{:016x}", ctf_evo::game::Outcome::hash(&outcomes));
                bar.inc(1);
            }
            let all = rates.clone();
            let (rs, gs) = (median(&mut rates), median(&mut game_rates));
            if !a.json {
                let line = format!("{}: {games} games of {k} v {k}, random networks of {} connections: {:.3} M robot-steps/s, {:.1} games/s (median of {}; {} robot-steps per run)", backend.name(), a.connections, rs / 1e6, gs, a.repeats, robot_steps, k = cfg.game.team_size);
                if bar.is_hidden() {
                    println!("{line}");
                } else {
                    bar.println(line);
                }
            }
            runs.push(BenchRun {
                backend: backend.name(),
                games,
                robot_steps,
                robot_steps_per_s: rs,
                games_per_s: gs,
                all_robot_steps_per_s: all,
                outcome_hash: hash,
            });
        }
    }
    bar.finish_and_clear();
    if let Some(p) = &a.csv {
        let mut out =
            String::from("backend,games,team_size,connections,max_steps,robot_steps,robot_steps_per_s,games_per_s\n");
        for r in &runs {
            // the backend quoted, as its name holds commas; the numbers bare
            let f = [
                r.backend.clone(),
                r.games.to_string(),
                cfg.game.team_size.to_string(),
                a.connections.to_string(),
                cfg.game.max_steps.to_string(),
                r.robot_steps.to_string(),
                format!("{:.0}", r.robot_steps_per_s),
                format!("{:.2}", r.games_per_s),
            ];
            out += &report::csv_record(&f, true);
            out.push('\n');
        }
        report::write_atomic(p, out.as_bytes())?;
    }
    if let Some(p) = &a.plot {
        let curves: Vec<ctf_evo::plot::Curve> = backends
            .iter()
            .map(|b| ctf_evo::plot::Curve {
                label: b.name(),
                points: runs
                    .iter()
                    .filter(|r| r.backend == b.name())
                    .map(|r| (r.games as f64, r.robot_steps_per_s / 1e6))
                    .collect(),
            })
            .collect();
        let title = format!(
            "Throughput, {k} v {k}, random networks of {} connections, games of at most {} steps",
            a.connections,
            cfg.game.max_steps,
            k = cfg.game.team_size
        );
        report::write_picture(p, &ctf_evo::plot::curves_svg(&title, "games per batch", "M robot-steps/s", &curves))?;
    }
    if a.json {
        let mut out = serde_json::json!({
            "games": a.games, "team_size": cfg.game.team_size, "connections": a.connections, "repeats": a.repeats,
            "runs": &runs, "config": cfg,
        });
        if let [r] = runs.as_slice() {
            // one measurement: its fields at the top level too, as before lists were allowed
            for (k, v) in serde_json::to_value(r)?.as_object().unwrap() {
                out[k] = v.clone();
            }
        }
        println!("{}", serde_json::to_string_pretty(&out)?);
    }
    Ok(())
}
