//! A replayed game as an animated GIF (the `gif` crate): every `every`-th frame drawn into a small
//! indexed image with the viewer's colours (no anti-aliasing, so a 7-colour palette is exact and LZW
//! compresses the unchanging maze well), trails of the last steps, and a progress bar along the foot.

use super::Replay;
use anyhow::{bail, Result};
use glam::DVec2;

/// How the GIF is drawn.
#[derive(Debug, Clone, Copy)]
pub struct GifOptions {
    /// Pixels per world unit (4 to 64).
    pub scale: u32,
    /// Draw every `every`-th frame (1 to 1000); the last frame is always drawn.
    pub every: usize,
    /// Time each frame shows, in hundredths of a second (2 to 100; browsers treat less than 2 as 10).
    pub delay_cs: u16,
    /// Steps of trail behind each robot (0 for none).
    pub trail: usize,
}

impl Default for GifOptions {
    /// 12 pixels a unit, every 5th frame at 25 frames a second (a 1000-step game in 8 s), 60-step trails.
    fn default() -> Self {
        GifOptions { scale: 12, every: 5, delay_cs: 4, trail: 60 }
    }
}

impl GifOptions {
    pub fn check(&self) -> Result<()> {
        if !(4..=64).contains(&self.scale) {
            bail!("gif scale {} is outside 4..=64 pixels a unit", self.scale);
        }
        if !(1..=1000).contains(&self.every) {
            bail!("gif frame step {} is outside 1..=1000", self.every);
        }
        if !(2..=100).contains(&self.delay_cs) {
            bail!("gif delay {} is outside 2..=100 hundredths of a second", self.delay_cs);
        }
        Ok(())
    }
}

const BACKGROUND: u8 = 0;
const WALL: u8 = 1;
const TEAM: [u8; 2] = [2, 3];
const TRAIL: [u8; 2] = [4, 5];
const BLACK: u8 = 6;
#[rustfmt::skip]
const PALETTE: [u8; 21] = [
    0xfa, 0xfa, 0xfa, 0x37, 0x47, 0x4f, 0xc6, 0x28, 0x28, 0x2e, 0x7d, 0x32,
    0xef, 0x9a, 0x9a, 0xa5, 0xd6, 0xa7, 0x00, 0x00, 0x00,
];
const BAR: u32 = 4;

/// An indexed image.
struct Canvas {
    w: u32,
    h: u32,
    px: Vec<u8>,
}

impl Canvas {
    fn set(&mut self, x: i64, y: i64, c: u8) {
        if x >= 0 && y >= 0 && (x as u32) < self.w && (y as u32) < self.h {
            self.px[y as usize * self.w as usize + x as usize] = c;
        }
    }

    fn rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, c: u8) {
        for y in y0.round() as i64..y1.round() as i64 {
            for x in x0.round() as i64..x1.round() as i64 {
                self.set(x, y, c);
            }
        }
    }

    /// The pixels whose centres are within `r` of `centre`.
    fn disc(&mut self, centre: DVec2, r: f64, c: u8) {
        for y in (centre.y - r).floor() as i64..=(centre.y + r).ceil() as i64 {
            for x in (centre.x - r).floor() as i64..=(centre.x + r).ceil() as i64 {
                if (DVec2::new(x as f64 + 0.5, y as f64 + 0.5) - centre).length_squared() <= r * r {
                    self.set(x, y, c);
                }
            }
        }
    }

    /// A line `width` pixels wide, stamped as discs every half pixel.
    fn line(&mut self, a: DVec2, b: DVec2, width: f64, c: u8) {
        let along = b - a;
        let n = (along.x.hypot(along.y) * 2.0).ceil().max(1.0) as usize;
        for i in 0..=n {
            self.disc(a + along * (i as f64 / n as f64), width / 2.0, c);
        }
    }
}

impl Replay {
    /// Game `game` as an animated GIF.
    pub fn to_gif(&self, game: usize, o: &GifOptions) -> Result<Vec<u8>> {
        o.check()?;
        let g = &self.games[game];
        let s = o.scale as f64;
        let (ww, wh) = (self.world[0].chars().count() as u32, self.world.len() as u32);
        let (w, h) = (ww * o.scale, wh * o.scale + BAR);
        if w > u16::MAX as u32 || h > u16::MAX as u32 {
            bail!("a {w} × {h} GIF is too large: choose a smaller scale");
        }
        let mut base = Canvas { w, h, px: vec![BACKGROUND; (w * h) as usize] };
        for (y, row) in self.world.iter().enumerate() {
            for (x, ch) in row.chars().enumerate() {
                if ch == '#' {
                    base.rect(x as f64 * s, y as f64 * s, (x + 1) as f64 * s, (y + 1) as f64 * s, WALL);
                }
            }
        }
        base.rect(0.0, (wh * o.scale) as f64, w as f64, h as f64, WALL);
        for (t, p) in g.goals.iter().enumerate() {
            let r = self.goal_radius * s;
            base.rect(p[0] * s - r - 1.0, p[1] * s - r - 1.0, p[0] * s + r + 1.0, p[1] * s + r + 1.0, BLACK);
            base.rect(p[0] * s - r, p[1] * s - r, p[0] * s + r, p[1] * s + r, TEAM[t]);
        }
        let mut out = Vec::new();
        {
            let mut enc = gif::Encoder::new(&mut out, w as u16, h as u16, &PALETTE)?;
            enc.set_repeat(gif::Repeat::Infinite)?;
            let last = g.poses.len() - 1;
            let mut picks: Vec<usize> = (0..=last).step_by(o.every).collect();
            if picks.last() != Some(&last) {
                picks.push(last);
            }
            let k = self.team_size;
            for (n, &f) in picks.iter().enumerate() {
                let mut c = Canvas { w, h, px: base.px.clone() };
                for i in 0..2 * k {
                    let t = i / k;
                    for step in f.saturating_sub(o.trail).max(1)..=f {
                        let (a, b) = (g.poses[step - 1][i], g.poses[step][i]);
                        c.line(DVec2::new(a[0], a[1]) * s, DVec2::new(b[0], b[1]) * s, (s / 6.0).max(1.5), TRAIL[t]);
                    }
                }
                for (i, p) in g.poses[f].iter().enumerate() {
                    let (at, r) = (DVec2::new(p[0], p[1]) * s, self.robot_radius * s);
                    c.disc(at, r + 1.0, BLACK);
                    c.disc(at, r, TEAM[i / k]);
                    let heading = DVec2::from_angle(p[2].to_radians());
                    c.line(at, at + heading * r * 1.4, (s / 6.0).max(1.5), BLACK);
                }
                let done = (w as f64 * f as f64 / last.max(1) as f64).round();
                c.rect(0.0, (wh * o.scale + 1) as f64, done, (h - 1) as f64, BACKGROUND);
                let mut frame = gif::Frame::from_indexed_pixels(w as u16, h as u16, c.px, None);
                // the last frame stays a second before the loop begins again
                frame.delay = if n + 1 == picks.len() { 100 } else { o.delay_cs };
                enc.write_frame(&frame)?;
            }
        }
        Ok(out)
    }
}
