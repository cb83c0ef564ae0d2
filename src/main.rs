//! The `ctf` command line (docs/USAGE.md). I/O and argument handling only; the work is in the library.
// The doc comments of the argument structs are clap's --help texts, written for a terminal, not Markdown.
#![allow(rustdoc::invalid_html_tags, rustdoc::broken_intra_doc_links)]

use anyhow::Result;
use clap::{Parser, Subcommand};
use cli::ancestry::{CiaoArgs, MasterArgs};
use cli::bench::BenchArgs;
use cli::evolve::EvolveArgs;
use cli::gpu_check::GpuCheckArgs;
use cli::play::PlayArgs;
use cli::render::RenderArgs;
use cli::sweep::SweepArgs;
use cli::tournament::TournamentArgs;
use cli::worlds::WorldsCmd;

mod cli;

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

fn run() -> Result<bool> {
    let cli = Cli::parse();
    match cli.cmd {
        Cmd::Worlds { cmd: WorldsCmd::Check { files } } => return cli::worlds::check(files),
        Cmd::Worlds { cmd: WorldsCmd::Generate { seed, varied, output } } => {
            cli::worlds::generate(&seed, varied, output)?
        }
        Cmd::Play(a) => cli::play::cmd_play(a)?,
        Cmd::Render(a) => cli::render::cmd_render(a)?,
        Cmd::Bench(a) => cli::bench::cmd_bench(a)?,
        Cmd::Evolve(a) => return cli::evolve::cmd_evolve(a),
        Cmd::Tournament(a) => cli::tournament::cmd_tournament(a)?,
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
