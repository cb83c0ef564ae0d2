//! `ctf worlds check` and `ctf worlds generate`.

use anyhow::Result;
use clap::Subcommand;
use ctf_evo::report;
use ctf_evo::world::{self, World};
use std::path::PathBuf;

#[derive(Subcommand)]
pub enum WorldsCmd {
    /// Validate world files (the built-in worlds when none are given); prints `file:line:col: message` for bad ones.
    Check { files: Vec<PathBuf> },
    /// Write a generated maze like world 7 (the mazes of `coevolution.generated_mazes`), or of varied shape.
    Generate {
        /// The maze's seed (a run's mazes are named `gen-<seed in hex>`, varied ones `genv-<seed in hex>`;
        /// a hex seed needs 0x or one of those prefixes, `genv-` giving a varied maze).
        seed: String,
        /// A maze of varied size and room size (`coevolution.maze_shapes = "varied"`).
        #[arg(long)]
        varied: bool,
        /// Output world file; standard output when absent.
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
}

pub fn check(files: Vec<PathBuf>) -> Result<bool> {
    let mut all_ok = true;
    let report = |r: std::result::Result<World, world::WorldError>, label: &str| match r {
        Ok(w) => {
            println!("ok {label}: {}×{}, {} free cells", w.width, w.height, w.free_cells().count());
            true
        }
        Err(e) => {
            println!("{e}");
            false
        }
    };
    if files.is_empty() {
        for (name, text) in world::EMBEDDED {
            let label = format!("worlds/{name}.txt");
            all_ok &= report(World::parse(text.as_bytes(), &label, name), &label);
        }
    }
    for f in files {
        all_ok &= report(World::load(&f), &f.display().to_string());
    }
    Ok(all_ok)
}

pub fn generate(seed: &str, varied: bool, output: Option<PathBuf>) -> Result<()> {
    let varied = varied || seed.starts_with("genv-");
    let parsed =
        match seed.strip_prefix("0x").or_else(|| seed.strip_prefix("gen-")).or_else(|| seed.strip_prefix("genv-")) {
            Some(hex) => u64::from_str_radix(hex, 16),
            None => seed.parse(),
        };
    let seed =
        parsed.map_err(|_| anyhow::anyhow!("seed {seed:?}: not a number (decimal, or hex after 0x, gen- or genv-)"))?;
    let w = ctf_evo::maze::generate_shaped(seed, varied);
    let like = if varied { "of varied shape" } else { "like world 7" };
    let text = format!("; Generated maze {} (ctf worlds generate), {like}.\n{}", w.name, w.to_text());
    match output {
        Some(p) => {
            report::write_atomic(&p, text.as_bytes())?;
            println!("{} written ({})", p.display(), w.name);
        }
        None => print!("{text}"),
    }
    Ok(())
}
