//! `ctf gpu-check`: what to run first on a machine with a GPU (or none): every adapter wgpu offers,
//! the pinned games played on each in every layout of the step against the CPU (a match, or the first
//! step, game, robot and field that differ), and robot-steps per second against the CPU's.

use anyhow::{bail, Result};
use clap::Args;
use ctf_evo::backend::cpu::CpuBackend;
use ctf_evo::backend::gpu::{GpuBackend, LookupMemory, SenseLayout, ShaderPath};
use ctf_evo::backend::Backend;
use ctf_evo::conformance::{compare, PinnedGames, Verdict, PINNED};
use std::time::Instant;

#[derive(Args)]
pub struct GpuCheckArgs {
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
    /// Check only adapter N (1-based, as listed).
    #[arg(long)]
    adapter: Option<usize>,
    /// Play only the first N games of each pinned set (a quicker check; default all of them).
    #[arg(long)]
    games: Option<usize>,
    /// Batch sizes of the speed measurement (default 256,4096 on software adapters, 1024,16384,65536
    /// on hardware GPUs).
    #[arg(long, value_delimiter = ',')]
    speed_games: Option<Vec<usize>>,
    /// Steps each game of the speed measurement plays at most.
    #[arg(long, default_value_t = 200)]
    speed_steps: u32,
    /// No speed measurement: the conformance checks only.
    #[arg(long)]
    no_speed: bool,
    /// CPU threads of the reference and of its speed (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

/// One pinned set of games in one layout on one adapter.
#[derive(serde::Serialize)]
struct Check {
    games: String,
    lookups: &'static str,
    sensing: &'static str,
    shader: &'static str,
    matches: bool,
    #[serde(flatten)]
    verdict: Option<Verdict>,
    /// Why the check could not be made (the step does not build, the device failed).
    error: Option<String>,
    seconds: f64,
}

#[derive(serde::Serialize)]
struct Speed {
    games: usize,
    robot_steps_per_s: f64,
    cpu_robot_steps_per_s: f64,
}

#[derive(serde::Serialize)]
struct Adapter {
    index: usize,
    adapter: String,
    /// Why the device could not be opened on it (then nothing was checked).
    error: Option<String>,
    checks: Vec<Check>,
    speed: Vec<Speed>,
}

fn layout_names(g: &GpuBackend) -> (&'static str, &'static str, &'static str) {
    (
        if g.lookups() == LookupMemory::Storage { "storage" } else { "uniform" },
        if g.sense_layout() == SenseLayout::Robot { "robot" } else { "sector" },
        if g.shader_path() == ShaderPath::Spirv { "SPIR-V" } else { "WGSL by wgpu" },
    )
}

/// Robot-steps per second of `backend` on the bench's workload of `games` games (random networks of
/// 50 connections), one timed run after one to compile.
fn speed(backend: &dyn Backend, games: usize, steps: u32) -> Result<f64> {
    let mut cfg = ctf_evo::config::Config::default();
    cfg.game.max_steps = steps;
    let batch = ctf_evo::bench::workload(&cfg.validated()?, games, 50, 1)?;
    backend.prepare(&batch)?;
    let per_game = batch.robots_per_game() as u64;
    let t0 = Instant::now();
    let outcomes = backend.play_outcomes(batch)?;
    let s = t0.elapsed().as_secs_f64();
    Ok(outcomes.iter().map(|o| o.step as u64).sum::<u64>() as f64 * per_game as f64 / s)
}

pub fn cmd_gpu_check(a: GpuCheckArgs) -> Result<bool> {
    if a.speed_games.as_ref().is_some_and(|g| g.contains(&0)) || a.speed_steps == 0 || a.games == Some(0) {
        bail!("--games, --speed-games and --speed-steps must be at least 1");
    }
    let pinned = PINNED.map(|p| PinnedGames { games: a.games.map_or(p.games, |n| n.min(p.games)), ..p });
    let cpu = CpuBackend::new(a.threads)?;
    let adapters = GpuBackend::open_each();
    if let Some(n) = a.adapter {
        if n == 0 || n > adapters.len() {
            bail!("--adapter {n}: there are {} adapters (1 to {})", adapters.len(), adapters.len());
        }
    }
    let sizes_for = |g: &GpuBackend| match (&a.speed_games, a.no_speed) {
        (_, true) => vec![],
        (Some(sizes), false) => sizes.clone(),
        (None, false) if g.is_software() => vec![256, 4096],
        (None, false) => vec![1024, 16384, 65536],
    };
    let total: usize = adapters
        .iter()
        .enumerate()
        .filter(|(i, _)| a.adapter.is_none_or(|n| n == i + 1))
        .filter_map(|(_, (_, g))| g.as_ref().ok())
        .map(|g| pinned.len() * g.every_layout().len() + sizes_for(g).len())
        .sum();
    let bar = indicatif::ProgressBar::new(total as u64);
    bar.set_style(indicatif::ProgressStyle::with_template("gpu-check {bar:30} {pos}/{len} {msg}").expect("a template"));
    let say = |line: String| {
        if a.json {
        } else if bar.is_hidden() {
            println!("{line}");
        } else {
            bar.println(line);
        }
    };
    say(format!("reference: {}; {} adapter(s)", cpu.name(), adapters.len()));
    let mut report = Vec::new();
    let mut cpu_speed: std::collections::HashMap<usize, f64> = Default::default();
    for (i, (described, opened)) in adapters.into_iter().enumerate() {
        if a.adapter.is_some_and(|n| n != i + 1) {
            continue;
        }
        let g = match opened {
            Ok(g) => g,
            Err(e) => {
                say(format!("adapter {}: {described}: cannot be used: {e:#}", i + 1));
                let error = Some(format!("{e:#}"));
                report.push(Adapter { index: i + 1, adapter: described, error, checks: vec![], speed: vec![] });
                continue;
            }
        };
        say(format!("adapter {}: {}", i + 1, g.adapter()));
        let mut checks = Vec::new();
        for pinned in pinned {
            say(format!("  {pinned}"));
            let batch = pinned.batch()?;
            for layout in g.every_layout() {
                let (lookups, sensing, shader) = layout_names(&layout);
                bar.set_message(format!("adapter {}: {} {lookups} {sensing} {shader}", i + 1, pinned.world));
                let t0 = Instant::now();
                let result = compare(&cpu, &layout, &batch);
                let seconds = t0.elapsed().as_secs_f64();
                let what = format!("    lookups {lookups:<7} sensing {sensing:<6} {shader:<12}");
                let check = match result {
                    Ok(v) => {
                        match &v.difference {
                            None => say(format!("{what} match {} ({seconds:.1} s)", v.state_hash)),
                            Some(d) => {
                                say(format!("{what} DIFFERS: {} for {}; first {d}", v.state_hash, v.cpu_state_hash))
                            }
                        }
                        let matches = v.matches();
                        Check {
                            games: pinned.to_string(),
                            lookups,
                            sensing,
                            shader,
                            matches,
                            verdict: Some(v),
                            error: None,
                            seconds,
                        }
                    }
                    Err(e) => {
                        say(format!("{what} FAILED: {e:#}"));
                        let error = Some(format!("{e:#}"));
                        Check {
                            games: pinned.to_string(),
                            lookups,
                            sensing,
                            shader,
                            matches: false,
                            verdict: None,
                            error,
                            seconds,
                        }
                    }
                };
                checks.push(check);
                bar.inc(1);
            }
        }
        let mut speeds = Vec::new();
        for games in sizes_for(&g) {
            bar.set_message(format!("adapter {}: speed at {games} games", i + 1));
            let on_gpu = speed(&g, games, a.speed_steps)?;
            let on_cpu = match cpu_speed.get(&games) {
                Some(&s) => s,
                None => {
                    let s = speed(&cpu, games, a.speed_steps)?;
                    cpu_speed.insert(games, s);
                    s
                }
            };
            {
                say(format!(
                    "  speed, {games} games of random networks, {} steps: {:.3} M robot-steps/s, CPU {:.3} M ({:.2}x)",
                    a.speed_steps,
                    on_gpu / 1e6,
                    on_cpu / 1e6,
                    on_gpu / on_cpu
                ));
                speeds.push(Speed { games, robot_steps_per_s: on_gpu, cpu_robot_steps_per_s: on_cpu });
            }
            bar.inc(1);
        }
        report.push(Adapter { index: i + 1, adapter: g.adapter(), error: None, checks, speed: speeds });
    }
    bar.finish_and_clear();
    let all: Vec<&Check> = report.iter().flat_map(|r| &r.checks).collect();
    let matched = all.iter().filter(|c| c.matches).count();
    let used = report.iter().filter(|r| r.error.is_none()).count();
    say(format!("{matched} of {} checks match the CPU on {used} adapter(s)", all.len()));
    if a.json {
        let out = serde_json::json!({
            "reference": cpu.name(), "adapters": report, "checks": all.len(), "matched": matched,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    }
    Ok(matched == all.len())
}
