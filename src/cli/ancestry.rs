//! `ctf ciao` and `ctf master`: a run's champions against each other, from its hall of fame
//! (`ctf_evo::evolve::ancestry`), written as a picture and a CSV.

use anyhow::{bail, Result};
use clap::Args;
use ctf_evo::backend;
use ctf_evo::config::Config;
use ctf_evo::evolve::ancestry::{self, Cells};
use ctf_evo::evolve::hall::HallEntry;
use ctf_evo::evolve::matches::{self, Wld};
use ctf_evo::report;
use ctf_evo::world::{self, World};
use std::path::PathBuf;

#[derive(Args)]
pub struct CiaoArgs {
    /// The champions of every this many generations (and the last).
    #[arg(long, default_value_t = 10)]
    every: usize,
    /// Reciprocal pairs per cell.
    #[arg(long, default_value_t = 4)]
    pairs: usize,
    #[command(flatten)]
    view: RunView,
}

/// What `ciao` and `master` read and where they write.
#[derive(Args)]
pub struct RunView {
    /// A run directory written by `ctf evolve` (its config.toml and hall.jsonl).
    run: PathBuf,
    /// The picture, .png or .svg (default RUN/ciao.png or RUN/master.png); the CSV goes beside it as .csv.
    #[arg(short, long)]
    output: Option<PathBuf>,
    #[arg(long)]
    quiet: bool,
    #[arg(long, default_value = "auto")]
    backend: String,
    #[arg(long)]
    threads: Option<usize>,
}

#[derive(Args)]
pub struct MasterArgs {
    /// Play the champions of every this many generations (1: all).
    #[arg(long, default_value_t = 1)]
    every: usize,
    /// The opponents: the champions of every this many generations (and the last).
    #[arg(long, default_value_t = 10)]
    opponents_every: usize,
    /// Reciprocal pairs against each opponent.
    #[arg(long, default_value_t = 1)]
    pairs: usize,
    #[command(flatten)]
    view: RunView,
}

/// A played matrix: the rows' and columns' generations, the records, the world's name.
struct Played {
    rows: Vec<u32>,
    cols: Vec<u32>,
    m: Vec<Vec<Wld>>,
    world: String,
}

/// The champions `pick` chooses from the run's hall of fame as rows and as columns, and their matrix
/// played in the run's last-stage world with a progress bar.
fn play(
    view: &RunView,
    pick: impl Fn(&[HallEntry]) -> (Vec<&HallEntry>, Vec<&HallEntry>),
    cells: Cells,
) -> Result<Played> {
    let cfg = Config::load(&view.run.join("config.toml"))?;
    let hall = ctf_evo::rundir::load_hall(&view.run.join("hall.jsonl"), &cfg.net)?;
    let w: World = world::training_worlds().swap_remove(ctf_evo::evolve::champion::CHAMPION_WORLD);
    let (rows, cols) = pick(&hall);
    let backend = backend::select(&view.backend, view.threads)?;
    let bar = if view.quiet { indicatif::ProgressBar::hidden() } else { indicatif::ProgressBar::new(1000) };
    let what = format!("{} champions against {}", rows.len(), cols.len());
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!("{{bar:40}} {what} {{percent}}% [{{elapsed}}<{{eta}}]"))
            .expect("valid template"),
    );
    let m =
        ancestry::matrix(&cfg, &w, &rows, &cols, cells, backend.as_ref(), &|f| bar.set_position((f * 1000.0) as u64))?;
    bar.finish_and_clear();
    let gens = |v: &[&HallEntry]| v.iter().map(|h| h.generation).collect::<Vec<_>>();
    Ok(Played { rows: gens(&rows), cols: gens(&cols), m, world: w.name })
}

/// Write the CSV beside the picture and the picture, and say so.
fn write(out: &std::path::Path, csv: &str, svg: &str, games: usize) -> Result<()> {
    report::write_atomic(&out.with_extension("csv"), csv.as_bytes())?;
    report::write_picture(out, svg)?;
    println!("{} and {} written ({games} games)", out.display(), out.with_extension("csv").display());
    Ok(())
}

pub fn cmd_ciao(a: CiaoArgs) -> Result<()> {
    if a.every == 0 || a.pairs == 0 {
        bail!("--every and --pairs must be at least 1");
    }
    let Played { rows: gens, m, world, .. } = play(
        &a.view,
        |h| (ancestry::every(h, a.every), ancestry::every(h, a.every)),
        Cells { pairs: a.pairs, seed: ancestry::CIAO_SEED },
    )?;
    let mut csv = String::from("generation,opponent_generation,wins,losses,draws,score\n");
    for (r, row) in gens.iter().zip(&m) {
        for (c, rec) in gens.iter().zip(row) {
            let score = format!("{:.4}", ancestry::score(rec));
            let f = [r.to_string(), c.to_string(), rec[0].to_string(), rec[1].to_string(), rec[2].to_string(), score];
            csv.push_str(&report::csv_record(&f, false));
            csv.push('\n');
        }
    }
    let labels: Vec<String> = gens.iter().map(|g| g.to_string()).collect();
    let scores: Vec<Vec<f64>> = m.iter().map(|row| row.iter().map(ancestry::score).collect()).collect();
    let title = format!("CIAO: {} champions, {} reciprocal pairs a cell, {world}", gens.len(), a.pairs);
    let svg = ctf_evo::plot::heatmap_svg(&title, "opponent's generation", "champion's generation", &labels, &scores);
    let out = a.view.output.clone().unwrap_or_else(|| a.view.run.join("ciao.png"));
    write(&out, &csv, &svg, gens.len() * gens.len() * a.pairs * 2)
}

pub fn cmd_master(a: MasterArgs) -> Result<()> {
    if a.every == 0 || a.opponents_every == 0 || a.pairs == 0 {
        bail!("--every, --opponents-every and --pairs must be at least 1");
    }
    let Played { rows: gens, cols: opponents, m, world } = play(
        &a.view,
        |h| (ancestry::every(h, a.every), ancestry::every(h, a.opponents_every)),
        Cells { pairs: a.pairs, seed: ancestry::MASTER_SEED },
    )?;
    let mut csv = String::from("generation,games,wins,losses,draws,score\n");
    let (mut win, mut loss) = (Vec::new(), Vec::new());
    for (g, row) in gens.iter().zip(&m) {
        let t = matches::total(row);
        let n = t.iter().sum::<u32>();
        let score = format!("{:.4}", ancestry::score(&t));
        let f = [g.to_string(), n.to_string(), t[0].to_string(), t[1].to_string(), t[2].to_string(), score];
        csv.push_str(&report::csv_record(&f, false));
        csv.push('\n');
        win.push((*g as f64, t[0] as f64 / n as f64));
        loss.push((*g as f64, t[1] as f64 / n as f64));
    }
    let curves = [
        ctf_evo::plot::Curve { label: "wins".into(), points: win },
        ctf_evo::plot::Curve { label: "losses".into(), points: loss },
    ];
    let title = format!("Master tournament: each champion against {} of the run's champions, {world}", opponents.len());
    let svg = ctf_evo::plot::lines_svg(&title, "generation", "share of games", &curves, 0.0, 1.0);
    let out = a.view.output.clone().unwrap_or_else(|| a.view.run.join("master.png"));
    write(&out, &csv, &svg, gens.len() * opponents.len() * a.pairs * 2)
}
