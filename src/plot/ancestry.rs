//! The charts of a run's champions against each other: the CIAO heat map and the master tournament's
//! lines.

use super::{header, legend, xml_escape, Curve, Panel};
use std::fmt::Write as _;

/// A heat map of scores in [−1, 1] (red: the row wins, blue: the column wins), rows and columns
/// labelled: the CIAO matrix, row = current champion, column = opponent.
pub fn heatmap_svg(title: &str, xlabel: &str, ylabel: &str, labels: &[String], m: &[Vec<f64>]) -> String {
    let n = labels.len().max(1) as f64;
    let cell = (560.0 / n).clamp(4.0, 40.0);
    let (x0, y0) = (90.0, 50.0);
    let side = cell * n;
    let (w, h) = ((x0 + side + 110.0).max(24.0 + 7.5 * title.chars().count() as f64), y0 + side + 70.0);
    let mut s = header(w, h);
    let _ = writeln!(
        s,
        r##"<text x="{x0}" y="30" font-size="14" font-weight="bold" fill="#222">{}</text>"##,
        xml_escape(title)
    );
    let colour = |v: f64| {
        let v = v.clamp(-1.0, 1.0);
        let (r, g, b) = if v >= 0.0 {
            (255.0, 255.0 * (1.0 - v), 255.0 * (1.0 - v))
        } else {
            (255.0 * (1.0 + v), 255.0 * (1.0 + v), 255.0)
        };
        format!("#{:02x}{:02x}{:02x}", r as u8, g as u8, b as u8)
    };
    for (i, row) in m.iter().enumerate() {
        for (j, &v) in row.iter().enumerate() {
            let _ = writeln!(
                s,
                r#"<rect x="{:.1}" y="{:.1}" width="{cell:.1}" height="{cell:.1}" fill="{}"/>"#,
                x0 + j as f64 * cell,
                y0 + i as f64 * cell,
                colour(v)
            );
        }
    }
    let _ =
        writeln!(s, r##"<rect x="{x0}" y="{y0}" width="{side:.1}" height="{side:.1}" fill="none" stroke="#444"/>"##);
    let step = (14.0 / cell).ceil().max(1.0) as usize;
    for (k, l) in labels.iter().enumerate().filter(|(k, _)| k % step == 0 || *k + 1 == labels.len()) {
        let c = (k as f64 + 0.5) * cell;
        let _ = writeln!(
            s,
            r##"<text x="{:.1}" y="{:.1}" font-size="10" text-anchor="end" fill="#333">{}</text>"##,
            x0 - 4.0,
            y0 + c + 3.0,
            xml_escape(l)
        );
        let _ = writeln!(
            s,
            r##"<text x="{:.1}" y="{:.1}" font-size="10" text-anchor="middle" fill="#333">{}</text>"##,
            x0 + c,
            y0 + side + 14.0,
            xml_escape(l)
        );
    }
    let _ = writeln!(
        s,
        r##"<text x="{:.1}" y="{:.1}" font-size="12" text-anchor="middle" fill="#333">{}</text>"##,
        x0 + side / 2.0,
        y0 + side + 34.0,
        xml_escape(xlabel)
    );
    let (lx, ly) = (x0 - 60.0, y0 + side / 2.0);
    let _ = writeln!(
        s,
        r##"<text x="{lx}" y="{ly}" font-size="12" text-anchor="middle" fill="#333" transform="rotate(-90 {lx} {ly})">{}</text>"##,
        xml_escape(ylabel)
    );
    // the colour key
    let kx = x0 + side + 30.0;
    for k in 0..=20 {
        let v = 1.0 - k as f64 / 10.0;
        let _ = writeln!(
            s,
            r#"<rect x="{kx}" y="{:.1}" width="16" height="{:.1}" fill="{}"/>"#,
            y0 + k as f64 * side / 21.0,
            side / 21.0 + 0.5,
            colour(v)
        );
    }
    for (v, k) in [("+1 row wins", 0.0), ("0", 10.0), ("−1 column wins", 20.0)] {
        let _ = writeln!(
            s,
            r##"<text x="{}" y="{:.1}" font-size="10" fill="#333">{v}</text>"##,
            kx - 10.0,
            y0 + (k + 0.5) * side / 21.0
                + 3.0
                + if k == 20.0 {
                    16.0
                } else if k == 0.0 {
                    -12.0
                } else {
                    0.0
                }
        );
    }
    s.push_str("</svg>\n");
    s
}

/// Lines over a linear x axis, e.g. a master tournament's score per generation.
pub fn lines_svg(title: &str, xlabel: &str, ylabel: &str, curves: &[Curve], ymin: f64, ymax: f64) -> String {
    const COLORS: [&str; 4] = ["#2ca02c", "#d62728", "#1f77b4", "#9467bd"];
    let (w, h) = (760.0, 400.0);
    let mut s = header(w, h);
    let xs = curves.iter().flat_map(|c| c.points.iter().map(|p| p.0));
    let xmax = xs.fold(1.0f64, f64::max);
    let p = Panel { x0: 80.0, y0: 40.0, w: w - 110.0, h: h - 100.0, xmin: 0.0, xmax, ymin, ymax };
    p.axes(&mut s, &xml_escape(title), &xml_escape(xlabel), &xml_escape(ylabel), false, true);
    let mut items = Vec::new();
    for (i, c) in curves.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        p.line(&mut s, c.points.iter().copied(), color, 1.5);
        items.push((c.label.as_str(), color));
    }
    legend(&mut s, p.x0 + 10.0, p.y0 + 18.0, &items);
    s.push_str("</svg>\n");
    s
}
