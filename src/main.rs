//! The `ctf` command line (SPEC §7). I/O and argument handling only; the work is in the library.
// The doc comments of the argument structs are clap's --help texts, written for a terminal, not Markdown.
#![allow(rustdoc::invalid_html_tags, rustdoc::broken_intra_doc_links)]

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};
use cli::ancestry::{CiaoArgs, MasterArgs};
use cli::bench::BenchArgs;
use cli::gpu_check::GpuCheckArgs;
use cli::render::{RenderArgs, ReplayArgs};
use cli::sweep::SweepArgs;
use cli::worlds::WorldsCmd;
use ctf_evo::backend::{self, Backend};
use ctf_evo::config::{Config, ValidConfig};
use ctf_evo::game::{Batch, GameSpec, RUNNING};
use ctf_evo::player;
use ctf_evo::report;
use ctf_evo::result::Winner;
use ctf_evo::rng::derive;
use ctf_evo::world;
use std::path::PathBuf;
use std::time::Instant;

mod cli;

/// The seed of `ctf tournament`'s starts (its default), and of the champion's recorded games.
const TOURNAMENT_SEED: u64 = 240;

#[derive(Parser)]
#[command(name = "ctf", version, about = "Evolve neural robot controllers for Capture the Flag")]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// World files: check them.
    Worlds {
        #[command(subcommand)]
        cmd: WorldsCmd,
    },
    /// Play games between two controllers and count the outcomes.
    Play(PlayArgs),
    /// Draw a replay: a still of the paths (SVG, PNG), the interactive viewer (HTML) or an animation (GIF).
    Render(RenderArgs),
    /// Measure throughput in robot-steps per second.
    Bench(BenchArgs),
    /// Evolve a population with the bimodal competitive fitness.
    Evolve(EvolveArgs),
    /// Play controllers against an opponent on a fixed set of starts, with 95% intervals.
    Tournament(TournamentArgs),
    /// Evolve every cell of seeds × modes × populations × team sizes at once, in shared batches.
    Sweep(SweepArgs),
    /// CIAO matrix of a run: its champions of every k-th generation against each other (heat map, CSV).
    Ciao(CiaoArgs),
    /// Master tournament of a run: each generation's champion against the run's champions (plot, CSV).
    Master(MasterArgs),
    /// Every GPU adapter here: the pinned games on each in every layout against the CPU, and its speed.
    GpuCheck(GpuCheckArgs),
}

#[derive(Args)]
struct EvolveArgs {
    /// incremental (worlds 01 → 07, cycling) or all-in-one (world 07 only); default from the config.
    #[arg(long)]
    mode: Option<String>,
    /// coevolution (the default: several peers, hall-of-fame opponents, fitness sharing, a champion
    /// chosen without kb) or paper (the paper's pipeline, the baseline); default from the config.
    #[arg(long)]
    method: Option<String>,
    /// Population size (even, at least 4).
    #[arg(long)]
    pop: Option<u32>,
    #[arg(long)]
    generations: Option<u32>,
    #[arg(long)]
    seed: Option<u64>,
    /// Run directory (default runs/<mode>-<seed>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Continue the run in --out from its checkpoint.
    #[arg(long)]
    resume: bool,
    /// Checkpoint every N generations.
    #[arg(long)]
    checkpoint_every: Option<u32>,
    /// Validation games per candidate against kb in world 07 that pick champion.json at the end (0: none).
    #[arg(long)]
    champion_games: Option<u32>,
    /// At the end, record the run's champion (champion.json, else best.json) in N games against kb
    /// in the evaluation world, the first N of `ctf tournament`'s, to OUT/champion-games.json (for
    /// watching only: nothing of the run depends on them).
    #[arg(long, default_value_t = 0)]
    replay_champion: usize,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    #[command(flatten)]
    common: Common,
}

#[derive(Args)]
struct TournamentArgs {
    /// Controllers to evaluate: kb, idle, random:SEED or genome files (e.g. runs/incremental-1/best.json).
    #[arg(long, num_args = 1.., required = true)]
    controller: Vec<String>,
    /// The opponent.
    #[arg(long, default_value = "kb")]
    vs: String,
    #[arg(long, default_value_t = 240)]
    games: usize,
    /// The tournament world (default: the evaluation world).
    #[arg(long, default_value = "eval")]
    world: String,
    /// Seed of the fixed set of starts.
    #[arg(long, default_value_t = TOURNAMENT_SEED)]
    seed: u64,
    #[arg(long)]
    json: bool,
    /// Write the Figure 6 chart, .svg or .png.
    #[arg(long)]
    plot: Option<PathBuf>,
    // `--replay-games` numbers the games of every controller in turn: controller c's game i is
    // c × games + i (the controller plays red in its even games)
    #[command(flatten)]
    replay: ReplayArgs,
    #[command(flatten)]
    common: Common,
}

#[derive(Args, Clone)]
struct Common {
    /// A TOML config with game and network parameters (defaults for anything it leaves out).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Robots per team (1 to 8); overrides the config.
    #[arg(long)]
    team_size: Option<u32>,
    /// Steps after which a game is a draw; overrides the config.
    #[arg(long)]
    max_steps: Option<u32>,
    /// cpu, gpu or auto.
    #[arg(long, default_value = "auto")]
    backend: String,
    /// CPU threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

impl Common {
    /// The config file (or the defaults) with the command line's values applied, checked once.
    fn config(&self) -> Result<ValidConfig> {
        self.config_with(|_| Ok(()))
    }

    /// As [`Common::config`], with a command's own values applied by `edit` before the check.
    fn config_with(&self, edit: impl FnOnce(&mut Config) -> Result<()>) -> Result<ValidConfig> {
        let mut cfg = match &self.config {
            Some(p) => Config::read(p)?,
            None => Config::default(),
        };
        if let Some(k) = self.team_size {
            cfg.game.team_size = k;
        }
        if let Some(m) = self.max_steps {
            cfg.game.max_steps = m;
        }
        edit(&mut cfg)?;
        cfg.validated().with_context(|| match &self.config {
            Some(p) => format!("{}: invalid config (with the command line's values)", p.display()),
            None => "invalid parameters".to_string(),
        })
    }

    fn backend(&self) -> Result<Box<dyn Backend>> {
        backend::select(&self.backend, self.threads)
    }
}

#[derive(Args)]
struct PlayArgs {
    /// World file, or a built-in world by name or number (01 … 07, eval).
    #[arg(long, default_value = "07")]
    world: String,
    /// Red controller: kb, idle, random:SEED or a genome file.
    #[arg(long, default_value = "kb")]
    red: String,
    /// Green controller: kb, idle, random:SEED or a genome file.
    #[arg(long, default_value = "idle")]
    green: String,
    /// Seed of the starts: game i starts from a seed derived from (seed, i).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[arg(long, default_value_t = 10)]
    games: usize,
    #[command(flatten)]
    replay: ReplayArgs,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    common: Common,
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
        let running = batch.games.iter().filter(|g| g.outcome == RUNNING).count();
        bar.set_position(batch.games.iter().map(|g| g.step as u64).max().unwrap_or(0));
        bar.set_message(format!("{running} games running"));
        if running == 0 {
            break;
        }
    }
    bar.finish_and_clear();
    Ok(())
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

fn cmd_play(a: PlayArgs) -> Result<()> {
    let cfg = a.common.config()?;
    if a.games == 0 {
        bail!("--games must be at least 1");
    }
    let w = world::resolve(&a.world)?;
    let red = player::parse(&a.red, &cfg.net)?;
    let green = player::parse(&a.green, &cfg.net)?;
    let backend = a.common.backend()?;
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
    let recorded = a.replay.record(&cfg, &w, &specs, &|_| (a.red.clone(), a.green.clone()))?;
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

/// One `ctf bench` measurement: a backend, a batch size and the median of the repeats.
static INTERRUPT: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

fn cmd_evolve(a: EvolveArgs) -> Result<bool> {
    let cfg = a.common.config_with(|cfg| {
        if let Some(m) = a.mode {
            cfg.evolve.mode = ctf_evo::config::Mode::parse(&m)?;
        }
        if let Some(m) = a.method {
            cfg.evolve.method = ctf_evo::config::Method::parse(&m)?;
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
    })?;
    let out = a.out.unwrap_or_else(|| PathBuf::from(format!("runs/{}-{}", cfg.evolve.mode.name(), cfg.evolve.seed)));
    let backend = a.common.backend()?;
    ctrlc::set_handler(|| INTERRUPT.store(true, std::sync::atomic::Ordering::SeqCst))
        .context("cannot install the Ctrl-C handler")?;
    let opts =
        ctf_evo::rundir::RunOptions { out: out.clone(), resume: a.resume, progress: !a.quiet, interrupt: &INTERRUPT };
    let s = ctf_evo::rundir::run(&cfg, &opts, backend.as_ref())?;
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
        let (specs, labels) = cli::render::tournament_games(&entrants, &kb, a.replay_champion, TOURNAMENT_SEED);
        let path = out.join("champion-games.json");
        let all = ReplayArgs { replay: Some(path.clone()), replay_games: "all".into(), replay_readings: false };
        let n = all.record(&cfg, &w, &specs, &labels)?;
        println!("{n} of its games against kb in {} -> {}", w.name, path.display());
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

fn cmd_tournament(a: TournamentArgs) -> Result<()> {
    let cfg = a.common.config()?;
    if a.games == 0 {
        bail!("--games must be at least 1");
    }
    let w = world::resolve(&a.world)?;
    let opponent = player::parse(&a.vs, &cfg.net)?;
    let controllers =
        a.controller.iter().map(|c| Ok((c.clone(), player::parse(c, &cfg.net)?))).collect::<Result<Vec<_>>>()?;
    let backend = a.common.backend()?;
    let records = ctf_evo::eval::tournament(&cfg, &w, &controllers, &opponent, a.games, a.seed, backend.as_ref())?;
    let vs = (a.vs.clone(), opponent);
    let (specs, labels) = cli::render::tournament_games(&controllers, &vs, a.games, a.seed);
    if let Some(file) = &a.replay.replay {
        let n = a.replay.record(&cfg, &w, &specs, &labels)?;
        eprintln!("replay of {n} game(s) written to {}", file.display());
    }
    if let Some(p) = &a.plot {
        let title = format!("{} games against {} in {}", a.games, a.vs, w.name);
        report::write_picture(p, &ctf_evo::plot::tournament_svg(&title, &a.vs, &records))?;
    }
    if a.json {
        // what the controllers do, from the same games replayed on the CPU (outside the hashed state)
        let team_of: Vec<usize> = (0..specs.len()).map(|i| (i % a.games) % 2).collect();
        let group: Vec<usize> = (0..specs.len()).map(|i| i / a.games).collect();
        let behaviour =
            ctf_evo::behaviour::measure(&cfg, std::slice::from_ref(&w), &specs, &team_of, &group, controllers.len())?;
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
        if let Some(p) = &a.plot {
            println!("chart written to {}", p.display());
        }
    }
    Ok(())
}

fn run() -> Result<bool> {
    let cli = Cli::parse();
    match cli.cmd {
        Cmd::Worlds { cmd: WorldsCmd::Check { files } } => return cli::worlds::check(files),
        Cmd::Worlds { cmd: WorldsCmd::Generate { seed, output } } => cli::worlds::generate(&seed, output)?,
        Cmd::Play(a) => cmd_play(a)?,
        Cmd::Render(a) => cli::render::cmd_render(a)?,
        Cmd::Bench(a) => cli::bench::cmd_bench(a)?,
        Cmd::Evolve(a) => return cmd_evolve(a),
        Cmd::Tournament(a) => cmd_tournament(a)?,
        Cmd::Sweep(a) => cli::sweep::cmd_sweep(a)?,
        Cmd::Ciao(a) => cli::ancestry::cmd_ciao(a)?,
        Cmd::Master(a) => cli::ancestry::cmd_master(a)?,
        Cmd::GpuCheck(a) => return cli::gpu_check::cmd_gpu_check(a),
    }
    Ok(true)
}

fn main() {
    // Mesa's Vulkan device-select layer only orders the devices (the GPU backend ranks the adapters
    // itself), and on a headless machine it prints "error: XDG_RUNTIME_DIR is invalid" twice while
    // looking for a display: off unless the user asked it to pick a device. Set before any thread starts.
    if std::env::var_os("MESA_VK_DEVICE_SELECT").is_none() && std::env::var_os("NODEVICE_SELECT").is_none() {
        std::env::set_var("NODEVICE_SELECT", "1");
    }
    match run() {
        Ok(true) => {}
        Ok(false) => std::process::exit(1),
        Err(e) => {
            eprintln!("ctf: error: {e:#}");
            std::process::exit(1);
        }
    }
}
