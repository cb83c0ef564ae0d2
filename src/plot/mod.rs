//! Charts as SVG (rasterised to PNG by `report::svg_to_png` with the shipped font): the three-panel
//! training record like the paper's Figure 5 and the grouped tournament bars like its Figure 6.

use crate::eval::Record;
use crate::evolve::GenerationStats;
use crate::report::FONT_FAMILY;
use std::fmt::Write as _;

mod ancestry;
mod curves;
pub use ancestry::{heatmap_svg, lines_svg};
pub use curves::{curves_svg, Curve};

/// A "nice" tick step (1, 2 or 5 × 10^k) giving about `n` ticks over `span`.
fn tick_step(span: f64, n: f64) -> f64 {
    let raw = (span / n).max(1e-12);
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    mag * if f < 1.5 {
        1.0
    } else if f < 3.5 {
        2.0
    } else if f < 7.5 {
        5.0
    } else {
        10.0
    }
}

fn fmt_tick(v: f64, step: f64) -> String {
    if step >= 1.0 {
        format!("{}", v.round() as i64)
    } else {
        let digits = (-step.log10()).ceil() as usize;
        format!("{v:.digits$}")
    }
}

/// One panel: a plotting area with axes, ticks and labels, mapping data to pixels.
struct Panel {
    x0: f64,
    y0: f64,
    w: f64,
    h: f64,
    xmin: f64,
    xmax: f64,
    ymin: f64,
    ymax: f64,
}

impl Panel {
    fn px(&self, x: f64) -> f64 {
        self.x0 + (x - self.xmin) / (self.xmax - self.xmin).max(1e-12) * self.w
    }
    fn py(&self, y: f64) -> f64 {
        self.y0 + self.h - (y - self.ymin) / (self.ymax - self.ymin).max(1e-12) * self.h
    }

    fn axes(&self, s: &mut String, title: &str, xlabel: &str, ylabel: &str, integer_y: bool, x_ticks: bool) {
        let _ = writeln!(
            s,
            r##"<rect x="{}" y="{}" width="{}" height="{}" fill="#ffffff" stroke="#444" stroke-width="1"/>"##,
            self.x0, self.y0, self.w, self.h
        );
        let _ = writeln!(
            s,
            r##"<text x="{}" y="{}" font-size="14" font-weight="bold" fill="#222">{title}</text>"##,
            self.x0,
            self.y0 - 8.0
        );
        let ys = if integer_y {
            tick_step(self.ymax - self.ymin, 5.0).max(1.0)
        } else {
            tick_step(self.ymax - self.ymin, 5.0)
        };
        let mut y = (self.ymin / ys).ceil() * ys;
        while y <= self.ymax + 1e-9 {
            let py = self.py(y);
            let _ = writeln!(
                s,
                r##"<line x1="{}" y1="{py:.1}" x2="{}" y2="{py:.1}" stroke="#e0e0e0" stroke-width="1"/>"##,
                self.x0,
                self.x0 + self.w
            );
            let _ = writeln!(
                s,
                r##"<text x="{}" y="{:.1}" font-size="11" text-anchor="end" fill="#333">{}</text>"##,
                self.x0 - 5.0,
                py + 4.0,
                fmt_tick(y, ys)
            );
            y += ys;
        }
        let xs = tick_step(self.xmax - self.xmin, 8.0).max(1.0);
        let mut x = (self.xmin / xs).ceil() * xs;
        while x_ticks && x <= self.xmax + 1e-9 {
            let px = self.px(x);
            let _ = writeln!(
                s,
                r##"<line x1="{px:.1}" y1="{}" x2="{px:.1}" y2="{}" stroke="#444" stroke-width="1"/>"##,
                self.y0 + self.h,
                self.y0 + self.h + 4.0
            );
            let _ = writeln!(
                s,
                r##"<text x="{px:.1}" y="{}" font-size="11" text-anchor="middle" fill="#333">{}</text>"##,
                self.y0 + self.h + 16.0,
                fmt_tick(x, xs)
            );
            x += xs;
        }
        let _ = writeln!(
            s,
            r##"<text x="{}" y="{}" font-size="12" text-anchor="middle" fill="#333">{xlabel}</text>"##,
            self.x0 + self.w / 2.0,
            self.y0 + self.h + 32.0
        );
        let (lx, ly) = (self.x0 - 44.0, self.y0 + self.h / 2.0);
        let _ = writeln!(
            s,
            r##"<text x="{lx}" y="{ly}" font-size="12" text-anchor="middle" fill="#333" transform="rotate(-90 {lx} {ly})">{ylabel}</text>"##
        );
    }

    fn line(&self, s: &mut String, pts: impl Iterator<Item = (f64, f64)>, color: &str, width: f64) {
        let p: Vec<String> = pts.map(|(x, y)| format!("{:.1},{:.1}", self.px(x), self.py(y))).collect();
        let _ = writeln!(
            s,
            r#"<polyline points="{}" fill="none" stroke="{color}" stroke-width="{width}" stroke-linejoin="round"/>"#,
            p.join(" ")
        );
    }
}

fn header(w: f64, h: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="{FONT_FAMILY}">"#
    );
    let _ = writeln!(s, r##"<rect width="{w}" height="{h}" fill="#fafafa"/>"##);
    s
}

fn legend(s: &mut String, x: f64, y: f64, items: &[(&str, &str)]) {
    let mut cx = x;
    for (label, color) in items {
        let _ = writeln!(
            s,
            r##"<rect x="{cx}" y="{}" width="14" height="10" fill="{color}" stroke="#444" stroke-width="0.5"/>"##,
            y - 9.0
        );
        let _ = writeln!(s, r##"<text x="{}" y="{y}" font-size="11" fill="#333">{label}</text>"##, cx + 18.0);
        cx += 28.0 + 7.0 * label.len() as f64;
    }
}

/// The training record (Figure 5): best/mean/worst fitness, wins per generation, current world; for a
/// coevolution run also the progress records and the diversity measures.
pub fn training_svg(title: &str, rows: &[GenerationStats], world_names: &[String]) -> String {
    let (w, ph) = (900.0, 190.0);
    let extra = rows.iter().any(|r| r.diversity.is_some());
    let h = 60.0 + if extra { 5.0 } else { 3.0 } * (ph + 70.0);
    let mut s = header(w, h);
    let _ = writeln!(
        s,
        r##"<text x="{}" y="26" font-size="16" font-weight="bold" text-anchor="middle" fill="#111">{title}</text>"##,
        w / 2.0
    );
    let gmax = rows.last().map_or(1.0, |r| r.generation as f64).max(1.0);
    let (x0, pw) = (80.0, w - 110.0);
    // fitness
    let fmin = rows.iter().map(|r| r.worst).fold(0.0f64, f64::min).floor();
    let fmax = rows.iter().map(|r| r.best).fold(0.5f64, f64::max).ceil();
    let p = Panel { x0, y0: 70.0, w: pw, h: ph, xmin: 0.0, xmax: gmax, ymin: fmin, ymax: fmax };
    p.axes(&mut s, "Selection fitness", "generation", "fitness", false, true);
    let zero = p.py(0.0);
    let _ = writeln!(
        s,
        r##"<line x1="{x0}" y1="{zero:.1}" x2="{}" y2="{zero:.1}" stroke="#999" stroke-dasharray="3 3"/>"##,
        x0 + pw
    );
    p.line(&mut s, rows.iter().map(|r| (r.generation as f64, r.worst)), "#bdbdbd", 1.2);
    p.line(&mut s, rows.iter().map(|r| (r.generation as f64, r.mean)), "#1e88e5", 1.4);
    p.line(&mut s, rows.iter().map(|r| (r.generation as f64, r.best)), "#212121", 1.8);
    legend(&mut s, x0 + pw - 260.0, 62.0, &[("best", "#212121"), ("mean", "#1e88e5"), ("worst", "#bdbdbd")]);
    // wins per generation
    let games = rows.iter().map(|r| r.games).max().unwrap_or(1) as f64;
    let p = Panel { x0, y0: 70.0 + ph + 70.0, w: pw, h: ph, xmin: 0.0, xmax: gmax, ymin: 0.0, ymax: games };
    p.axes(&mut s, "Population wins per generation (games with a winner)", "generation", "wins", true, true);
    let bw = (pw / gmax).max(1.0);
    for r in rows {
        let (x, y) = (p.px(r.generation as f64) - bw, p.py(r.wins as f64));
        let _ = writeln!(
            s,
            r##"<rect x="{x:.1}" y="{y:.1}" width="{bw:.1}" height="{:.1}" fill="#43a047"/>"##,
            p.py(0.0) - y
        );
    }
    // current world
    let nw = world_names.len().max(1) as f64;
    let p = Panel { x0, y0: 70.0 + 2.0 * (ph + 70.0), w: pw, h: ph, xmin: 0.0, xmax: gmax, ymin: 0.5, ymax: nw + 0.5 };
    p.axes(&mut s, "Training world", "generation", "world", true, true);
    let idx = |name: &str| world_names.iter().position(|n| n == name).map_or(0.0, |i| i as f64 + 1.0);
    let mut pts = Vec::new();
    for r in rows {
        let wv = idx(&r.world);
        pts.push((r.generation as f64 - 1.0, wv));
        pts.push((r.generation as f64, wv));
    }
    p.line(&mut s, pts.into_iter(), "#6d4c41", 2.0);
    if extra {
        // progress: the generation champion's (wins − losses) / games on fixed validation starts
        let p = Panel { x0, y0: 70.0 + 3.0 * (ph + 70.0), w: pw, h: ph, xmin: 0.0, xmax: gmax, ymin: -1.0, ymax: 1.0 };
        p.axes(
            &mut s,
            "Generation champion on fixed starts in 07-maze (measurement only): (wins − losses) / games",
            "generation",
            "score",
            false,
            true,
        );
        let zero = p.py(0.0);
        let _ = writeln!(
            s,
            r##"<line x1="{x0}" y1="{zero:.1}" x2="{}" y2="{zero:.1}" stroke="#999" stroke-dasharray="3 3"/>"##,
            x0 + pw
        );
        let score = |r: &[u32; 3]| (r[0] as f64 - r[1] as f64) / (r.iter().sum::<u32>().max(1) as f64);
        let measured: Vec<(f64, &crate::evolve::Progress)> =
            rows.iter().filter_map(|r| r.progress.as_ref().map(|p| (r.generation as f64, p))).collect();
        p.line(&mut s, measured.iter().map(|(g, q)| (*g, score(&q.kb))), "#e53935", 1.6);
        p.line(&mut s, measured.iter().map(|(g, q)| (*g, score(&q.past))), "#3949ab", 1.6);
        legend(
            &mut s,
            x0 + pw - 330.0,
            70.0 + 3.0 * (ph + 70.0) + 20.0,
            &[("against kb", "#e53935"), ("against earlier champions", "#3949ab")],
        );
        // diversity
        let dmax = rows.iter().filter_map(|r| r.diversity.map(|d| d.distance)).fold(1.0f64, f64::max);
        let p = Panel { x0, y0: 70.0 + 4.0 * (ph + 70.0), w: pw, h: ph, xmin: 0.0, xmax: gmax, ymin: 0.0, ymax: 1.0 };
        p.axes(&mut s, &format!("Diversity: distinct genomes (share), mean genome distance (/ {dmax:.1}), spread of distance travelled (/ 10)"), "generation", "share", false, true);
        let div: Vec<(f64, crate::evolve::diversity::Diversity)> =
            rows.iter().filter_map(|r| r.diversity.map(|d| (r.generation as f64, d))).collect();
        p.line(&mut s, div.iter().map(|(g, d)| (*g, d.distinct)), "#212121", 1.6);
        p.line(&mut s, div.iter().map(|(g, d)| (*g, d.distance / dmax)), "#8e24aa", 1.4);
        p.line(&mut s, div.iter().map(|(g, d)| (*g, (d.spread / 10.0).min(1.0))), "#00897b", 1.4);
        legend(
            &mut s,
            x0 + pw - 330.0,
            70.0 + 4.0 * (ph + 70.0) + 20.0,
            &[("distinct", "#212121"), ("distance", "#8e24aa"), ("spread", "#00897b")],
        );
    }
    s.push_str("</svg>\n");
    s
}

/// The tournament chart (Figure 6): per controller, its wins (dark), the opponent's wins (shaded) and
/// draws (open), each with its 95% Wilson interval.
pub fn tournament_svg(title: &str, opponent: &str, records: &[Record]) -> String {
    let n = records.len().max(1) as f64;
    let group = 150.0;
    let w = 140.0 + n * group;
    let h = 420.0;
    let mut s = header(w, h);
    let _ = writeln!(
        s,
        r##"<text x="{}" y="26" font-size="16" font-weight="bold" text-anchor="middle" fill="#111">{title}</text>"##,
        w / 2.0
    );
    let games = records.iter().map(|r| r.games).max().unwrap_or(1) as f64;
    let p = Panel { x0: 80.0, y0: 60.0, w: w - 110.0, h: h - 140.0, xmin: 0.0, xmax: n, ymin: 0.0, ymax: games };
    p.axes(&mut s, "", "", "games", true, false);
    let styles = [("#263238", "#263238"), ("#90a4ae", "#90a4ae"), ("#ffffff", "#263238")];
    for (i, r) in records.iter().enumerate() {
        let gx = p.px(i as f64);
        let bars = [(r.wins, r.wins_ci), (r.losses, r.losses_ci), (r.draws, r.draws_ci)];
        let bw = 34.0;
        for (j, (v, ci)) in bars.iter().enumerate() {
            let x = gx + 22.0 + j as f64 * (bw + 6.0);
            let y = p.py(*v as f64);
            let (fill, stroke) = styles[j];
            let _ = writeln!(
                s,
                r#"<rect x="{x:.1}" y="{y:.1}" width="{bw}" height="{:.1}" fill="{fill}" stroke="{stroke}" stroke-width="1.2"/>"#,
                p.py(0.0) - y
            );
            let (lo, hi) = (p.py(ci.0 * r.games as f64), p.py(ci.1 * r.games as f64));
            let cx = x + bw / 2.0;
            let _ = writeln!(
                s,
                r##"<line x1="{cx:.1}" y1="{lo:.1}" x2="{cx:.1}" y2="{hi:.1}" stroke="#d32f2f" stroke-width="1.5"/>"##
            );
            for yy in [lo, hi] {
                let _ = writeln!(
                    s,
                    r##"<line x1="{:.1}" y1="{yy:.1}" x2="{:.1}" y2="{yy:.1}" stroke="#d32f2f" stroke-width="1.5"/>"##,
                    cx - 6.0,
                    cx + 6.0
                );
            }
        }
        let label: String = short_label(&r.label).chars().take(22).collect();
        let _ = writeln!(
            s,
            r##"<text x="{:.1}" y="{}" font-size="11" text-anchor="middle" fill="#222">{}</text>"##,
            gx + group / 2.0,
            p.y0 + p.h + 18.0,
            xml_escape(&label)
        );
    }
    legend(
        &mut s,
        80.0,
        h - 30.0,
        &[("controller wins", "#263238"), (&format!("{opponent} wins"), "#90a4ae"), ("draws", "#ffffff")],
    );
    let _ = writeln!(
        s,
        r##"<text x="{}" y="{}" font-size="11" fill="#d32f2f">| 95% Wilson interval</text>"##,
        w - 190.0,
        h - 30.0
    );
    s.push_str("</svg>\n");
    s
}

/// A chart label for a controller: a run's `…/NAME/best.json` or `…/NAME/champion.json` is NAME, another
/// genome file its stem.
pub fn short_label(label: &str) -> String {
    let p = std::path::Path::new(label);
    if p.extension().is_some_and(|e| e == "json") {
        let stem = p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        match p.parent().and_then(|d| d.file_name()) {
            Some(dir) if stem == "best" || stem == "champion" => return dir.to_string_lossy().into_owned(),
            _ => return stem,
        }
    }
    label.to_string()
}

pub fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_are_short() {
        assert_eq!(short_label("runs/reproduction/all-in-one-2/best.json"), "all-in-one-2");
        assert_eq!(short_label("runs/reproduction/incremental-1/champion.json"), "incremental-1");
        assert_eq!(short_label("genomes/kb-beater.json"), "kb-beater");
        assert_eq!(short_label("random:3"), "random:3");
    }

    #[test]
    fn ticks_are_nice() {
        assert_eq!(tick_step(10.0, 5.0), 2.0);
        assert_eq!(tick_step(300.0, 8.0), 50.0);
        assert_eq!(tick_step(3.5, 5.0), 0.5);
        assert_eq!(fmt_tick(0.5, 0.5), "0.5");
        assert_eq!(fmt_tick(100.0, 50.0), "100");
    }
}
