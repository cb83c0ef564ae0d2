//! Lines over a logarithmic x axis: `ctf bench`'s throughput against batch size.

use super::{header, legend, xml_escape, Panel};
use std::fmt::Write as _;

/// One line of a [`curves_svg`] chart: a label and its (x, y) points, x > 0.
pub struct Curve {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// Lines over a logarithmic x axis (ticks at the points' x values), e.g. throughput against batch size.
pub fn curves_svg(title: &str, xlabel: &str, ylabel: &str, curves: &[Curve]) -> String {
    const COLORS: [&str; 6] = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"];
    let (w, h) = (760.0, 420.0);
    let mut s = header(w, h);
    let xs: Vec<f64> = curves.iter().flat_map(|c| c.points.iter().map(|p| p.0.max(1e-9).log10())).collect();
    let ymax = curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)).fold(0.0f64, f64::max);
    let (xmin, xmax) =
        (xs.iter().copied().fold(f64::INFINITY, f64::min), xs.iter().copied().fold(f64::NEG_INFINITY, f64::max));
    let (xmin, xmax) = if xmin.is_finite() && xmax > xmin { (xmin, xmax) } else { (0.0, 1.0) };
    let pad = (xmax - xmin) * 0.03;
    let p = Panel {
        x0: 80.0,
        y0: 40.0,
        w: w - 110.0,
        h: h - 110.0,
        xmin: xmin - pad,
        xmax: xmax + pad,
        ymin: 0.0,
        ymax: (ymax * (1.1 + 0.08 * curves.len() as f64)).max(1e-9),
    };
    p.axes(&mut s, &xml_escape(title), &xml_escape(xlabel), &xml_escape(ylabel), false, false);
    let mut ticks: Vec<f64> = curves.iter().flat_map(|c| c.points.iter().map(|q| q.0)).collect();
    ticks.sort_by(f64::total_cmp);
    ticks.dedup();
    for t in ticks {
        let px = p.px(t.log10());
        let _ = writeln!(
            s,
            r##"<line x1="{px:.1}" y1="{}" x2="{px:.1}" y2="{}" stroke="#444" stroke-width="1"/>"##,
            p.y0 + p.h,
            p.y0 + p.h + 4.0
        );
        let _ = writeln!(
            s,
            r##"<text x="{px:.1}" y="{}" font-size="11" text-anchor="middle" fill="#333">{}</text>"##,
            p.y0 + p.h + 16.0,
            t
        );
    }
    let mut items = Vec::new();
    for (i, c) in curves.iter().enumerate() {
        let color = COLORS[i % COLORS.len()];
        p.line(&mut s, c.points.iter().map(|q| (q.0.log10(), q.1)), color, 2.0);
        for q in &c.points {
            let _ =
                writeln!(s, r#"<circle cx="{:.1}" cy="{:.1}" r="3" fill="{color}"/>"#, p.px(q.0.log10()), p.py(q.1));
        }
        items.push((c.label.clone(), color));
    }
    // one line each above the curves (the y range has room for them), cut to the plot's width (a GPU's
    // adapter name with its driver runs long)
    let fits = ((p.w - 40.0) / 7.0) as usize;
    for (i, (label, color)) in items.iter().enumerate() {
        let label = if label.chars().count() > fits {
            format!("{}…", label.chars().take(fits - 1).collect::<String>())
        } else {
            label.clone()
        };
        legend(&mut s, p.x0 + 10.0, p.y0 + 18.0 + 16.0 * i as f64, &[(&xml_escape(&label), color)]);
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_curve_label_is_cut_to_the_plot() {
        let long = "gpu: llvmpipe (LLVM 15.0.6, 256 bits) (Vulkan, Cpu, llvmpipe Mesa 22.3.6 (LLVM 15.0.6)), lookups in uniform buffers";
        let curves = [
            Curve { label: "cpu".into(), points: vec![(1.0, 1.0), (4.0, 2.0)] },
            Curve { label: long.into(), points: vec![(1.0, 0.5), (4.0, 1.5)] },
        ];
        let svg = curves_svg("t", "x", "y", &curves);
        assert!(
            !svg.contains(long) && svg.contains("gpu: llvmpipe (LLVM 15.0.6, 256 bits)") && svg.contains('…'),
            "{svg}"
        );
        assert!(svg.contains(">cpu<"));
        // each label on its own line
        let ys: Vec<&str> = svg
            .lines()
            .filter(|l| l.starts_with("<text") && (l.contains(">cpu<") || l.contains('…')))
            .map(|l| l.split("y=\"").nth(1).unwrap().split('"').next().unwrap())
            .collect();
        assert_eq!(ys.len(), 2);
        assert_ne!(ys[0], ys[1]);
    }
}
