//! Files at the edge of the program: atomic writes, replays (every robot's pose at every step) and their
//! pictures (SVG, rasterised to PNG by resvg), in the manner of the paper's Figure 2b.

use crate::fixed::{pos_to_f64, ANGLE_ONE_TURN};
use crate::game::{Batch, Robot};
use crate::net::{Genome, NetConfig};
use crate::world::World;
use anyhow::{bail, Context, Result};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// Write a file atomically: a temporary file beside it, flushed, then renamed over the target.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    use std::io::Write;
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create directory", dir.display()))?;
    let name = path.file_name().with_context(|| format!("{}: not a file path", path.display()))?;
    let tmp = dir.join(format!(".{}.{}.tmp", name.to_string_lossy(), std::process::id()));
    let written = std::fs::File::create(&tmp).and_then(|mut f| f.write_all(bytes).and_then(|_| f.sync_all()));
    if let Err(e) = written {
        // a full disk or a file-size limit: the target keeps its last good contents, the partial copy goes
        std::fs::remove_file(&tmp).ok();
        bail!("{}: cannot write ({e}); the file is unchanged", path.display());
    }
    std::fs::rename(&tmp, path).with_context(|| format!("{}: cannot rename into place", path.display()))?;
    Ok(())
}

/// One CSV record without its terminator, a field quoted only where it must be (`csv`'s
/// `QuoteStyle::Necessary`; `non_numeric` quotes every field that is not a number).
pub fn csv_record<S: AsRef<[u8]>>(fields: impl IntoIterator<Item = S>, non_numeric: bool) -> String {
    let style = if non_numeric { csv::QuoteStyle::NonNumeric } else { csv::QuoteStyle::Necessary };
    let mut w = csv::WriterBuilder::new().has_headers(false).quote_style(style).from_writer(Vec::new());
    // writing to memory has no I/O to fail; the fields are this crate's own numbers and names
    w.write_record(fields).expect("a CSV record in memory");
    let mut line = String::from_utf8(w.into_inner().expect("a CSV record in memory")).unwrap_or_default();
    line.pop();
    line
}

/// The records of a CSV text after its header line, each with the line it starts on (1-based); a
/// malformed record (an unclosed quote, invalid UTF-8) is refused naming `path` and the line.
pub fn csv_rows(text: &str, path: &Path) -> Result<Vec<(u64, Vec<String>)>> {
    let mut r = csv::ReaderBuilder::new().has_headers(true).flexible(true).from_reader(text.as_bytes());
    r.records()
        .map(|rec| {
            let rec = rec.map_err(|e| anyhow::anyhow!("{}: malformed CSV: {e}", path.display()))?;
            Ok((rec.position().map_or(0, |p| p.line()), rec.iter().map(str::to_string).collect()))
        })
        .collect()
}

/// A recorded game: the world, the goals, and every robot's pose (x, y, heading in degrees) per step,
/// frame 0 being the start. Red robots come first in each frame.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Replay {
    pub format: String,
    pub version: u32,
    pub world_name: String,
    pub world: Vec<String>,
    pub team_size: usize,
    pub robot_radius: f64,
    pub goal_radius: f64,
    pub capture_radius: f64,
    pub goals: [[f64; 2]; 2],
    pub red: String,
    pub green: String,
    pub outcome: String,
    pub capture_step: Option<u32>,
    pub frames: Vec<Vec<[f64; 3]>>,
}

const REPLAY_FORMAT: &str = "ctf-evo replay";

fn round4(v: f64) -> f64 {
    (v * 10_000.0).round() / 10_000.0
}

/// Poses of one game's robots as a replay frame.
pub fn frame(robots: &[Robot]) -> Vec<[f64; 3]> {
    robots
        .iter()
        .map(|r| {
            [round4(pos_to_f64(r.x)), round4(pos_to_f64(r.y)), round4(r.heading as f64 * 360.0 / ANGLE_ONE_TURN as f64)]
        })
        .collect()
}

impl Replay {
    /// Start a replay of game `gi` of a batch that has not been stepped yet.
    pub fn begin(
        batch: &Batch,
        gi: usize,
        world: &World,
        cfg: &crate::config::Config,
        red: &str,
        green: &str,
    ) -> Replay {
        let g = &batch.games[gi];
        let per = batch.robots_per_game();
        Replay {
            format: REPLAY_FORMAT.into(),
            version: 1,
            world_name: world.name.clone(),
            world: world.to_text().lines().map(str::to_string).collect(),
            team_size: batch.params.team_size as usize,
            robot_radius: cfg.game.robot_radius,
            goal_radius: cfg.game.goal_radius,
            capture_radius: cfg.game.capture_radius,
            goals: [
                [pos_to_f64(g.goal_x[0]), pos_to_f64(g.goal_y[0])],
                [pos_to_f64(g.goal_x[1]), pos_to_f64(g.goal_y[1])],
            ],
            red: red.into(),
            green: green.into(),
            outcome: String::new(),
            capture_step: None,
            frames: vec![frame(&batch.robots[gi * per..(gi + 1) * per])],
        }
    }

    pub fn load(path: &Path) -> Result<Replay> {
        let text = std::fs::read_to_string(path).with_context(|| format!("{}: cannot read replay", path.display()))?;
        let r: Replay =
            serde_json::from_str(&text).map_err(|e| anyhow::anyhow!("{}: not a replay file: {e}", path.display()))?;
        if r.format != REPLAY_FORMAT || r.version != 1 {
            bail!("{}: format {:?} version {} is not a ctf-evo replay version 1", path.display(), r.format, r.version);
        }
        let world = World::parse(r.world.join("\n").as_bytes(), &format!("{} (world)", path.display()), &r.world_name)?;
        if !(1..=crate::layout::MAX_TEAM_SIZE as usize).contains(&r.team_size) {
            bail!("{}: team_size = {} is outside 1..={}", path.display(), r.team_size, crate::layout::MAX_TEAM_SIZE);
        }
        let n = 2 * r.team_size;
        if r.frames.is_empty() || r.frames.iter().any(|f| f.len() != n) {
            bail!("{}: every frame must hold {n} robots (2 × team_size)", path.display());
        }
        let inside = |x: f64, y: f64| {
            x.is_finite()
                && y.is_finite()
                && (0.0..=world.width as f64).contains(&x)
                && (0.0..=world.height as f64).contains(&y)
        };
        if !r.goals.iter().all(|g| inside(g[0], g[1]))
            || !r.frames.iter().flatten().all(|p| inside(p[0], p[1]) && p[2].is_finite())
        {
            bail!("{}: a pose or goal lies outside the world", path.display());
        }
        Ok(r)
    }

    /// The picture: maze, goals (with their capture circles), each robot's path, start poses (hollow) and
    /// end poses (filled), with a tick for the heading.
    pub fn to_svg(&self) -> String {
        const S: f64 = 32.0; // pixels per unit
        let (w, h) = (self.world.first().map_or(0, |r| r.len()), self.world.len());
        let (pw, ph) = (w as f64 * S, h as f64 * S);
        let colors = ["#c62828", "#2e7d32"];
        let light = ["#ef9a9a", "#a5d6a7"];
        let mut s = String::new();
        let _ = writeln!(
            s,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{}" height="{}" viewBox="-8 -8 {} {}">"#,
            pw + 16.0,
            ph + 16.0,
            pw + 16.0,
            ph + 16.0
        );
        let _ = writeln!(
            s,
            "<title>{}: red {} vs green {} — {}</title>",
            self.world_name, self.red, self.green, self.outcome
        );
        let _ = writeln!(s, r##"<rect x="-8" y="-8" width="{}" height="{}" fill="#37474f"/>"##, pw + 16.0, ph + 16.0);
        let _ = writeln!(s, r##"<rect x="0" y="0" width="{pw}" height="{ph}" fill="#fafafa"/>"##);
        for (y, row) in self.world.iter().enumerate() {
            for (x, c) in row.chars().enumerate() {
                if c == '#' {
                    let _ = writeln!(
                        s,
                        r##"<rect x="{}" y="{}" width="{S}" height="{S}" fill="#37474f"/>"##,
                        x as f64 * S,
                        y as f64 * S
                    );
                }
            }
        }
        for (t, g) in self.goals.iter().enumerate() {
            let _ = writeln!(
                s,
                r#"<circle cx="{:.1}" cy="{:.1}" r="{:.1}" fill="none" stroke="{}" stroke-width="1.5" stroke-dasharray="4 3"/>"#,
                g[0] * S,
                g[1] * S,
                self.capture_radius * S,
                colors[t]
            );
            let _ = writeln!(
                s,
                r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{}" stroke="#000" stroke-width="1"/>"##,
                (g[0] - self.goal_radius) * S,
                (g[1] - self.goal_radius) * S,
                2.0 * self.goal_radius * S,
                2.0 * self.goal_radius * S,
                colors[t]
            );
        }
        let n = 2 * self.team_size;
        for i in 0..n {
            let t = i / self.team_size;
            let mut pts = String::new();
            for f in &self.frames {
                let _ = write!(pts, "{:.1},{:.1} ", f[i][0] * S, f[i][1] * S);
            }
            let _ = writeln!(
                s,
                r#"<polyline points="{}" fill="none" stroke="{}" stroke-width="2" stroke-opacity="0.8" stroke-linejoin="round"/>"#,
                pts.trim_end(),
                colors[t]
            );
        }
        let pose = |s: &mut String, p: &[f64; 3], t: usize, filled: bool| {
            let (cx, cy, r) = (p[0] * S, p[1] * S, self.robot_radius * S);
            let a = p[2].to_radians();
            let fill = if filled { colors[t] } else { light[t] };
            let _ = writeln!(
                s,
                r##"<circle cx="{cx:.1}" cy="{cy:.1}" r="{r:.1}" fill="{fill}" stroke="#000" stroke-width="1"/>"##
            );
            let _ = writeln!(
                s,
                r##"<line x1="{cx:.1}" y1="{cy:.1}" x2="{:.1}" y2="{:.1}" stroke="#000" stroke-width="2"/>"##,
                cx + a.cos() * r * 1.4,
                cy + a.sin() * r * 1.4
            );
        };
        for i in 0..n {
            pose(&mut s, &self.frames[0][i], i / self.team_size, false);
        }
        let last = self.frames.last().expect("a replay has frames");
        for (i, f) in last.iter().enumerate().take(n) {
            pose(&mut s, f, i / self.team_size, true);
        }
        s.push_str("</svg>\n");
        s
    }
}

/// The one font of every picture, shipped in the repository (DejaVu Sans, see assets/), so that text
/// renders the same on a machine with no fonts installed.
pub const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
pub const FONT_FAMILY: &str = "DejaVu Sans";

/// Rasterise an SVG document to PNG bytes.
pub fn svg_to_png(svg: &str) -> Result<Vec<u8>> {
    use resvg::{tiny_skia, usvg};
    let mut opt = usvg::Options { font_family: FONT_FAMILY.into(), ..usvg::Options::default() };
    std::sync::Arc::make_mut(&mut opt.fontdb).load_font_data(FONT.to_vec());
    let tree = usvg::Tree::from_str(svg, &opt).context("internal SVG does not parse")?;
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height()).context("picture too large")?;
    resvg::render(&tree, tiny_skia::Transform::identity(), &mut pixmap.as_mut());
    pixmap.encode_png().context("PNG encoding failed")
}

/// Write an SVG document as `.svg` or `.png`, chosen by the file extension.
pub fn write_picture(path: &Path, svg: &str) -> Result<()> {
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("svg") => write_atomic(path, svg.as_bytes()),
        Some("png") => write_atomic(path, &svg_to_png(svg)?),
        _ => bail!("{}: the output must end in .svg or .png", path.display()),
    }
}

/// Genome files: the I/O edge of [`Genome`]'s JSON format (src/net.rs).
impl Genome {
    pub fn load(path: &Path, caps: &NetConfig) -> anyhow::Result<Genome> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| anyhow::anyhow!("{}: cannot read genome: {e}", path.display()))?;
        Genome::from_json(&text, caps).map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))
    }

    /// Write atomically (temp file + rename).
    pub fn save(&self, path: &Path) -> anyhow::Result<()> {
        write_atomic(path, self.to_json().as_bytes())
    }
}
