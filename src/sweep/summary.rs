//! A sweep's `summary.csv` (one row per cell), its chart, the manifest, and merging shards.

use super::*;

/// One row of `summary.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SummaryRow {
    pub cell: String,
    pub mode: String,
    pub population: u32,
    pub team_size: u32,
    pub seed: u64,
    pub generations: u32,
    /// The best fitness of the last generation.
    pub final_best: f64,
    /// The best fitness of any generation.
    pub best_ever: f64,
    pub first_win_win: Option<u32>,
    pub graduations: u32,
    /// The best genome's tournament against the knowledge-based controller.
    pub kb_games: u32,
    pub kb_wins: u32,
    pub kb_losses: u32,
    pub kb_draws: u32,
}

pub const SUMMARY_HEADER: &str = "cell,mode,population,team_size,seed,generations,final_best,best_ever,first_win_win,graduations,kb_games,kb_wins,kb_losses,kb_draws";

impl SummaryRow {
    pub fn csv(&self) -> String {
        let f = [
            self.cell.clone(),
            self.mode.clone(),
            self.population.to_string(),
            self.team_size.to_string(),
            self.seed.to_string(),
            self.generations.to_string(),
            self.final_best.to_string(),
            self.best_ever.to_string(),
            self.first_win_win.map(|g| g.to_string()).unwrap_or_default(),
            self.graduations.to_string(),
            self.kb_games.to_string(),
            self.kb_wins.to_string(),
            self.kb_losses.to_string(),
            self.kb_draws.to_string(),
        ];
        crate::report::csv_record(&f, false)
    }

    pub fn record(&self) -> Record {
        let n = self.kb_games;
        let w = crate::eval::wilson;
        Record {
            label: self.cell.clone(),
            games: n,
            wins: self.kb_wins,
            losses: self.kb_losses,
            draws: self.kb_draws,
            wins_ci: w(self.kb_wins, n, 1.96),
            losses_ci: w(self.kb_losses, n, 1.96),
            draws_ci: w(self.kb_draws, n, 1.96),
        }
    }
}

/// Parse a `summary.csv`.
pub fn parse_summary(text: &str, path: &Path) -> Result<Vec<SummaryRow>> {
    if text.lines().next() != Some(SUMMARY_HEADER) {
        bail!("{}: not a sweep summary.csv (the first line must be {SUMMARY_HEADER:?})", path.display());
    }
    crate::report::csv_rows(text, path)?
        .into_iter()
        .map(|(line, f)| {
            let bad = || anyhow::anyhow!("{}:{line}: malformed row {:?}", path.display(), f.join(","));
            if f.len() != 14 {
                return Err(bad());
            }
            let u = |k: usize| f[k].parse::<u32>().map_err(|_| bad());
            let x = |k: usize| f[k].parse::<f64>().map_err(|_| bad());
            Ok(SummaryRow {
                cell: f[0].to_string(),
                mode: f[1].to_string(),
                population: u(2)?,
                team_size: u(3)?,
                seed: f[4].parse().map_err(|_| bad())?,
                generations: u(5)?,
                final_best: x(6)?,
                best_ever: x(7)?,
                first_win_win: if f[8].is_empty() { None } else { Some(u(8)?) },
                graduations: u(9)?,
                kb_games: u(10)?,
                kb_wins: u(11)?,
                kb_losses: u(12)?,
                kb_draws: u(13)?,
            })
        })
        .collect()
}

/// Write `summary.csv` and `summary.png` (the cells' records against kb, grouped bars with 95%
/// intervals) into `dir`, atomically.
pub fn write_summary(dir: &Path, rows: &[SummaryRow], title: &str) -> Result<()> {
    let mut text = format!("{SUMMARY_HEADER}\n");
    for r in rows {
        text += &r.csv();
        text.push('\n');
    }
    crate::report::write_atomic(&dir.join("summary.csv"), text.as_bytes())?;
    let records: Vec<Record> = rows.iter().filter(|r| r.kb_games > 0).map(SummaryRow::record).collect();
    let svg = crate::plot::tournament_svg(title, "kb", &records);
    crate::report::write_picture(&dir.join("summary.png"), &svg)
}

/// What `sweep.json` in a sweep directory holds: the sweep and the shard it runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub format: String,
    pub fingerprint: String,
    pub shard: Option<Shard>,
    pub cells: Vec<String>,
    pub sweep: Sweep,
}

pub const MANIFEST_FORMAT: &str = "ctf-evo sweep v1";

impl Manifest {
    pub fn load(path: &Path) -> Result<Manifest> {
        let text = std::fs::read_to_string(path).with_context(|| format!("{}: cannot read", path.display()))?;
        let value: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| anyhow::anyhow!("{}: not a sweep manifest: {e}", path.display()))?;
        let mut m: Manifest = serde_json::from_value(value.clone())
            .map_err(|e| anyhow::anyhow!("{}: not a sweep manifest: {e}", path.display()))?;
        if m.format != MANIFEST_FORMAT {
            bail!("{}: format {:?}, expected {MANIFEST_FORMAT:?}", path.display(), m.format);
        }
        // a manifest written before a key existed holds the sweep as it was then: the keys it lacks take
        // the values of that time (Config::older_defaults), or the default where it has not changed
        m.sweep.base.older_defaults(|key| value["sweep"]["base"]["coevolution"].get(key).is_some());
        Ok(m)
    }
}

/// Join the summaries of the shards in `dirs` (each a sweep directory of the same sweep) into one, in
/// cell order; a duplicated cell or a different sweep is an error, missing cells are listed.
pub fn merge(dirs: &[PathBuf]) -> Result<(Manifest, Vec<SummaryRow>, Vec<String>)> {
    if dirs.is_empty() {
        bail!("--merge needs at least one sweep directory");
    }
    let mut first: Option<Manifest> = None;
    let mut rows: Vec<SummaryRow> = Vec::new();
    for d in dirs {
        let m = Manifest::load(&d.join("sweep.json"))?;
        if let Some(f) = &first {
            // as this version reads both (Manifest::load), so shards written by different versions of
            // one sweep merge
            if f.sweep.fingerprint() != m.sweep.fingerprint() {
                bail!(
                    "{}: a different sweep from {}:\n  {}",
                    d.display(),
                    dirs[0].display(),
                    f.sweep.differences(&m.sweep, "there").join("\n  ")
                );
            }
        }
        let p = d.join("summary.csv");
        let text = std::fs::read_to_string(&p)
            .with_context(|| format!("{}: cannot read (has this shard finished?)", p.display()))?;
        for r in parse_summary(&text, &p)? {
            if rows.iter().any(|x| x.cell == r.cell) {
                bail!("{}: cell {} is also in another shard", p.display(), r.cell);
            }
            rows.push(r);
        }
        first.get_or_insert(m);
    }
    let m = first.expect("one directory");
    let all: Vec<String> = m.sweep.cells()?.into_iter().map(|c| c.name).collect();
    rows.sort_by_key(|r| all.iter().position(|n| *n == r.cell).unwrap_or(usize::MAX));
    let missing = all.into_iter().filter(|n| !rows.iter().any(|r| &r.cell == n)).collect();
    Ok((Manifest { shard: None, cells: rows.iter().map(|r| r.cell.clone()).collect(), ..m }, rows, missing))
}
