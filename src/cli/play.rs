//! `ctf play`: games between two controllers, the outcomes counted, the state hash printed.

use super::common::{median, Common};
use super::render::ReplayArgs;
use anyhow::{bail, Result};
use clap::Args;
use ctf_evo::backend::Backend;
use ctf_evo::game::{Batch, GameSpec};
use ctf_evo::player;
use ctf_evo::result::Winner;
use ctf_evo::rng::derive;
use ctf_evo::world;
use std::time::Instant;

#[derive(Args)]
pub struct PlayArgs {
    /// World file, or a built-in world by name or number (01 … 07, eval).
    #[arg(long, default_value = "07")]
    pub world: String,
    /// Red controller: kb, idle, oracle, random:SEED or a genome file.
    #[arg(long, default_value = "kb")]
    pub red: String,
    /// Green controller: kb, idle, oracle, random:SEED or a genome file.
    #[arg(long, default_value = "idle")]
    pub green: String,
    /// Seed of the starts: game i starts from a seed derived from (seed, i).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(long, default_value_t = 10)]
    pub games: usize,
    #[command(flatten)]
    pub replay: ReplayArgs,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub common: Common,
}

/// Play a batch to the end in chunks of steps, with a progress bar over the step limit.
fn play_with_progress(b: &dyn Backend, batch: &mut Batch, show: bool) -> Result<()> {
    let max = batch.params.max_steps as u64;
    let bar = if show { indicatif::ProgressBar::new(max) } else { indicatif::ProgressBar::hidden() };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} step {pos}/{len} {msg} [{elapsed}]").expect("valid template"),
    );
    loop {
        // chunks of 200 steps: a progress update without re-uploading a GPU batch too often
        b.play_steps(batch, 200)?;
        let running = batch.games.iter().filter(|g| g.running()).count();
        bar.set_position(batch.games.iter().map(|g| g.step as u64).max().unwrap_or(0));
        bar.set_message(format!("{running} games running"));
        if running == 0 {
            break;
        }
    }
    bar.finish_and_clear();
    Ok(())
}

/// `ctf play` of more games than one chunk holds: the same totals and hash as one batch, from three
/// passes over chunks (ctf_evo::stream); no per-game results (`--json` leaves `results` out).
fn play_streamed(
    a: &PlayArgs,
    cfg: &ctf_evo::config::ValidConfig,
    w: &ctf_evo::world::World,
    red: &ctf_evo::game::Controller,
    green: &ctf_evo::game::Controller,
    chunk: u64,
    backend: &dyn Backend,
) -> Result<()> {
    let req = ctf_evo::stream::Request { cfg, world: w, red, green, seed: a.seed, games: a.games as u64 };
    let chunks = (a.games as u64).div_ceil(chunk);
    let bar = if a.json { indicatif::ProgressBar::hidden() } else { indicatif::ProgressBar::new(3 * chunks) };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} chunk {pos}/{len} (three passes) [{elapsed}<{eta}]")
            .expect("valid template"),
    );
    let t0 = Instant::now();
    let t = ctf_evo::stream::play_in_chunks(&req, chunk, backend, &|pass, done| {
        bar.set_position((pass as u64 - 1) * chunks + done)
    })?;
    bar.finish_and_clear();
    let secs = t0.elapsed().as_secs_f64();
    let hash = format!("{:016x}", t.state_hash);
    let recorded = a.replay.record(cfg, w, req.games, &|i| req.spec(i), &|_| (a.red.clone(), a.green.clone()))?;
    if a.json {
        let out = serde_json::json!({
            "games": a.games, "red_wins": t.red_wins, "green_wins": t.green_wins, "draws": t.draws,
            "median_capture_step": t.median_capture_step, "state_hash": hash, "backend": backend.name(),
            "world": w.name, "red": a.red, "green": a.green, "seed": a.seed,
            "robot_steps": t.robot_steps, "seconds": secs, "chunk_games": chunk, "config": cfg,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!("world {}: {} games, red {} vs green {}, backend {}", w.name, a.games, a.red, a.green, backend.name());
        println!("red wins {}, green wins {}, draws {}", t.red_wins, t.green_wins, t.draws);
        if let Some(m) = t.median_capture_step {
            println!("median capture step {m}");
        }
        println!("state_hash {hash}  ({secs:.2} s, in chunks of {chunk} games)");
        if let Some(p) = &a.replay.replay {
            println!("replay of {recorded} game(s) written to {}", p.display());
        }
    }
    Ok(())
}

pub fn cmd_play(a: PlayArgs) -> Result<()> {
    let cfg = a.common.config()?;
    if a.games == 0 {
        bail!("--games must be at least 1");
    }
    let w = world::resolve(&a.world)?;
    let red = player::parse(&a.red, &cfg.net)?;
    let green = player::parse(&a.green, &cfg.net)?;
    // a request larger than one chunk of bounded memory streams (ctf_evo::stream)
    let k = cfg.game.team_size;
    let state = red.memory_state(k, &w) + green.memory_state(k, &w);
    let json = if a.json { 512 } else { 0 };
    let per_game = ctf_evo::memory::bytes_per_game(cfg.game.team_size, state) + json;
    let chunk = super::common::chunk_games((ctf_evo::memory::CHUNK_BYTES / per_game).max(1) as u64)?;
    a.replay.check(&cfg, a.games as u64)?;
    let backend = a.common.backend()?;
    if a.games as u64 > chunk {
        return play_streamed(&a, &cfg, &w, &red, &green, chunk, backend.as_ref());
    }
    let specs: Vec<GameSpec> = (0..a.games as u64)
        .map(|i| GameSpec { world: 0, start_seed: derive(a.seed, i), red: red.clone(), green: green.clone() })
        .collect();
    let mut batch = Batch::new(&cfg, std::slice::from_ref(&w), &specs)?;
    let t0 = Instant::now();
    play_with_progress(backend.as_ref(), &mut batch, !a.json)?;
    let secs = t0.elapsed().as_secs_f64();
    let results = batch.results();
    let count = |o: Winner| results.iter().filter(|r| r.outcome == o).count();
    let (rw, gw, dr) = (count(Winner::Red), count(Winner::Green), count(Winner::Draw));
    let mut caps: Vec<f64> = results.iter().filter_map(|r| r.capture_step.map(|s| s as f64)).collect();
    let med = if caps.is_empty() { None } else { Some(median(&mut caps)) };
    let hash = format!("{:016x}", batch.state_hash());
    let spec = |i: u64| specs[i as usize].clone();
    let recorded = a.replay.record(&cfg, &w, a.games as u64, &spec, &|_| (a.red.clone(), a.green.clone()))?;
    if a.json {
        let out = serde_json::json!({
            "games": a.games, "red_wins": rw, "green_wins": gw, "draws": dr,
            "median_capture_step": med, "state_hash": hash, "backend": backend.name(),
            "world": w.name, "red": a.red, "green": a.green, "seed": a.seed,
            "robot_steps": batch.robot_steps(), "seconds": secs,
            "results": results, "config": cfg,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!("world {}: {} games, red {} vs green {}, backend {}", w.name, a.games, a.red, a.green, backend.name());
        println!("red wins {rw}, green wins {gw}, draws {dr}");
        if let Some(m) = med {
            println!("median capture step {m}");
        }
        println!("state_hash {hash}  ({:.2} s)", secs);
        if let Some(p) = &a.replay.replay {
            println!("replay of {recorded} game(s) written to {}", p.display());
        }
    }
    Ok(())
}
