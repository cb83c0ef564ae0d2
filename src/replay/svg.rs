//! The still picture of a replayed game: maze, goals, each robot's path, start and end poses (the
//! paper's Figure 2b).

use super::Replay;
use glam::DVec2;
use std::fmt::Write as _;

impl Replay {
    /// The picture: maze, goals (with their capture circles), each robot's path, start poses (hollow) and
    /// end poses (filled), with a tick for the heading.
    pub fn to_svg(&self, game: usize) -> String {
        let g = &self.games[game];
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
        let _ = writeln!(s, "<title>{}: red {} vs green {} — {}</title>", self.world_name, g.red, g.green, g.outcome);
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
        for (t, goal) in g.goals.iter().enumerate() {
            let _ = writeln!(
                s,
                r#"<circle cx="{:.1}" cy="{:.1}" r="{:.1}" fill="none" stroke="{}" stroke-width="1.5" stroke-dasharray="4 3"/>"#,
                goal[0] * S,
                goal[1] * S,
                self.capture_radius * S,
                colors[t]
            );
            let _ = writeln!(
                s,
                r##"<rect x="{:.1}" y="{:.1}" width="{:.1}" height="{:.1}" fill="{}" stroke="#000" stroke-width="1"/>"##,
                (goal[0] - self.goal_radius) * S,
                (goal[1] - self.goal_radius) * S,
                2.0 * self.goal_radius * S,
                2.0 * self.goal_radius * S,
                colors[t]
            );
        }
        let n = 2 * self.team_size;
        for i in 0..n {
            let t = i / self.team_size;
            let mut pts = String::new();
            for f in &g.poses {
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
            let (centre, r) = (DVec2::new(p[0], p[1]) * S, self.robot_radius * S);
            let (cx, cy) = (centre.x, centre.y);
            let tip = centre + DVec2::from_angle(p[2].to_radians()) * r * 1.4;
            let fill = if filled { colors[t] } else { light[t] };
            let _ = writeln!(
                s,
                r##"<circle cx="{cx:.1}" cy="{cy:.1}" r="{r:.1}" fill="{fill}" stroke="#000" stroke-width="1"/>"##
            );
            let _ = writeln!(
                s,
                r##"<line x1="{cx:.1}" y1="{cy:.1}" x2="{:.1}" y2="{:.1}" stroke="#000" stroke-width="2"/>"##,
                tip.x, tip.y
            );
        };
        for i in 0..n {
            pose(&mut s, &g.poses[0][i], i / self.team_size, false);
        }
        let last = g.poses.last().expect("a checked replay has frames");
        for (i, f) in last.iter().enumerate().take(n) {
            pose(&mut s, f, i / self.team_size, true);
        }
        s.push_str("</svg>\n");
        s
    }
}
