//! `ctf render`: a replay drawn as a still (SVG, PNG), a viewer page (HTML) or an animation (GIF); and
//! the `--replay` options that `ctf play` records games with.

use anyhow::{bail, Result};
use clap::Args;
use ctf_evo::config::ValidConfig;
use ctf_evo::game::{Controller, GameSpec};
use ctf_evo::replay::{self, gif::GifOptions, Pick, Replay};
use ctf_evo::report;
use ctf_evo::world::World;
use std::path::{Path, PathBuf};

#[derive(Args)]
pub struct RenderArgs {
    /// A replay written by `ctf play --replay` (version 1 or 2).
    replay: PathBuf,
    /// Output: .svg or .png (a still of the paths), .html (the interactive viewer, every game of the
    /// replay), .gif (an animation).
    #[arg(short, long)]
    output: PathBuf,
    /// Which game of the replay a still or a GIF shows (its position in the file, from 0).
    #[arg(long, default_value_t = 0)]
    game: usize,
    /// GIF: pixels per world unit.
    #[arg(long, default_value_t = GifOptions::default().scale)]
    scale: u32,
    /// GIF: draw every N-th step.
    #[arg(long, default_value_t = GifOptions::default().every)]
    every: usize,
    /// GIF: hundredths of a second per frame.
    #[arg(long, default_value_t = GifOptions::default().delay_cs)]
    delay: u16,
    /// GIF: steps of trail behind each robot.
    #[arg(long, default_value_t = GifOptions::default().trail)]
    trail: usize,
}

/// What `ctf play` and `ctf tournament` record: `--replay FILE`, `--replay-games`, `--replay-readings`.
#[derive(Args)]
pub struct ReplayArgs {
    /// Record games to this replay file (JSON): every pose and wheel command of every step.
    #[arg(long)]
    pub replay: Option<PathBuf>,
    /// Which games to record: `all` or a list such as 0,3,7.
    #[arg(long, default_value = "0")]
    pub replay_games: String,
    /// Record each robot's 150 readings at every step too (about 8 times the size; the viewer then
    /// draws the selected robot's sensing).
    #[arg(long)]
    pub replay_readings: bool,
}

impl ReplayArgs {
    /// Refuse, before any game is played, a replay that [`ReplayArgs::record`] would refuse after:
    /// a malformed list, a game past the `total`, more games than memory holds.
    pub fn check(&self, cfg: &ValidConfig, total: u64) -> Result<()> {
        if self.replay.is_none() {
            return Ok(());
        }
        let pick = Pick::parse(&self.replay_games)?;
        if let Pick::These(v) = &pick {
            pick.of(total as usize)?;
            if let Some(g) = v.iter().find(|&&g| g > u32::MAX as usize) {
                bail!("replay game {g}: a replay numbers games up to {}", u32::MAX);
            }
        }
        replay::ensure_fits(cfg, pick.count(total), self.replay_readings)?;
        Ok(())
    }

    /// Record the picked games of the `total` games of a request (`spec(i)` is game number i;
    /// `labels(i)` names its red and green sides) if a file was asked for; returns the games recorded.
    pub fn record(
        &self,
        cfg: &ValidConfig,
        w: &World,
        total: u64,
        spec: &dyn Fn(u64) -> GameSpec,
        labels: &dyn Fn(u64) -> (String, String),
    ) -> Result<usize> {
        let Some(path) = &self.replay else { return Ok(0) };
        self.check(cfg, total)?;
        let picks = Pick::parse(&self.replay_games)?.of(total as usize)?;
        let games: Vec<_> = picks
            .iter()
            .map(|&i| {
                let (red, green) = labels(i as u64);
                (i as u32, spec(i as u64), red, green)
            })
            .collect();
        let r = replay::record(cfg, w, &games, self.replay_readings)?;
        report::write_atomic(path, r.to_json().as_bytes())?;
        Ok(games.len())
    }
}

/// The names of the red and green sides of game number i of every entrant's tournament against
/// `vs` ([`ctf_evo::eval::entrant_game`]): the entrant plays red in its even games.
pub fn entrant_labels<'a>(
    entrants: &'a [(String, Controller)],
    vs: &'a str,
    games: u64,
) -> impl Fn(u64) -> (String, String) + 'a {
    move |i: u64| {
        let me = entrants[(i / games) as usize].0.clone();
        if (i % games).is_multiple_of(2) {
            (me, vs.to_string())
        } else {
            (vs.to_string(), me)
        }
    }
}

pub fn cmd_render(a: RenderArgs) -> Result<()> {
    let r = Replay::load(&a.replay)?;
    if a.game >= r.games.len() {
        bail!("{}: --game {} but the replay holds {} game(s)", a.replay.display(), a.game, r.games.len());
    }
    write(&r, &a, &a.output)?;
    println!("{} written", a.output.display());
    Ok(())
}

fn write(r: &Replay, a: &RenderArgs, out: &Path) -> Result<()> {
    match out.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("html") | Some("htm") => report::write_atomic(out, r.to_html().as_bytes()),
        Some("gif") => {
            let o = GifOptions { scale: a.scale, every: a.every, delay_cs: a.delay, trail: a.trail };
            report::write_atomic(out, &r.to_gif(a.game, &o)?)
        }
        Some("svg") | Some("png") => report::write_picture(out, &r.to_svg(a.game)),
        _ => bail!("{}: the output must end in .svg, .png, .html or .gif", out.display()),
    }
}
