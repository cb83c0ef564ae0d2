//! The emulated video range finder (SPEC §2): rays marched through the grid in integer arithmetic,
//! circle hits for robots and goals, 5 classes × 30 sectors of proximity readings.
//!
//! Formats: ray origins and distances Q10, directions Q14 (from the shared table), readings Q12.

use crate::fixed::{isqrt, tables, trig_index, DIR_SHIFT, GEO_ONE, GEO_SHIFT, VAL_ONE};
use crate::game::{Game, Robot, StepParams, WorldHeader};

pub const SECTORS: usize = 30;
pub const CLASSES: usize = 5;
pub const WALL: usize = 0;
pub const TEAMMATE: usize = 1;
pub const OPPONENT: usize = 2;
pub const OWN_GOAL: usize = 3;
pub const OPPONENT_GOAL: usize = 4;
pub const CLASS_NAMES: [&str; CLASSES] = ["wall", "teammate", "opponent", "own goal", "opponent goal"];

#[inline]
fn is_wall(cells: &[u32], w: &WorldHeader, x: i32, y: i32) -> bool {
    x < 0 || y < 0 || x >= w.width as i32 || y >= w.height as i32 || cells[(w.cell_offset + y as u32 * w.width + x as u32) as usize] != 0
}

/// Distance (Q10) from `(px, py)` along direction `(dx, dy)` (Q14) to the first wall, or `range` if
/// none is nearer. An exact grid walk without division in the loop: the next boundary crossed is the
/// axis with the smaller `s / |d|`, compared as `sx·|dy| <= sy·|dx|` (ties go to x). Bounds: `s` <=
/// range + 1024 <= 31·1024, so `s · 16384 < 2^30`.
pub fn march(cells: &[u32], w: &WorldHeader, px: i32, py: i32, dx: i32, dy: i32, range: i32) -> i32 {
    let (mut cx, mut cy) = (px >> GEO_SHIFT, py >> GEO_SHIFT);
    let (ax, ay) = (dx.abs(), dy.abs());
    let (step_x, step_y) = (dx.signum(), dy.signum());
    let mut sx = if dx > 0 { ((cx + 1) << GEO_SHIFT) - px } else { px - (cx << GEO_SHIFT) };
    let mut sy = if dy > 0 { ((cy + 1) << GEO_SHIFT) - py } else { py - (cy << GEO_SHIFT) };
    let one = 1 << DIR_SHIFT;
    loop {
        let take_x = ax != 0 && (ay == 0 || sx * ay <= sy * ax);
        if take_x {
            if sx * one >= range * ax {
                return range;
            }
            cx += step_x;
            if is_wall(cells, w, cx, cy) {
                return sx * one / ax;
            }
            sx += GEO_ONE;
        } else {
            if sy * one >= range * ay {
                return range;
            }
            cy += step_y;
            if is_wall(cells, w, cx, cy) {
                return sy * one / ay;
            }
            sy += GEO_ONE;
        }
    }
}

/// Distance (Q10) along direction `(dx, dy)` to a circle of radius `r` centred at `(wx, wy)` relative to
/// the ray origin, if the ray meets it ahead. Bounds: |w| < range + r < 31·1024, so each dot or cross
/// product is below |w|·|d| < 2^29.
#[inline]
pub fn circle_hit(wx: i32, wy: i32, r: i32, dx: i32, dy: i32) -> Option<i32> {
    let b = (wx * dx + wy * dy) >> DIR_SHIFT;
    if b <= 0 {
        return None;
    }
    let cr = (wx * dy - wy * dx) >> DIR_SHIFT;
    if cr.abs() >= r {
        return None;
    }
    Some((b - isqrt(r * r - cr * cr)).max(0))
}

/// A circle that may be seen: position relative to the robot (Q10), radius, class.
#[derive(Clone, Copy, Default)]
struct Seen {
    wx: i32,
    wy: i32,
    r: i32,
    class: u32,
}

/// Fill `out[..150]` with robot `me`'s readings, `out[class * 30 + sector]` = (R - t)/R in Q12 for the
/// nearest hit of that class over the sector's rays, 0 if none. Walls occlude robots and goals; robots
/// do not occlude each other. Circles out of range or behind the robot are culled before the rays.
pub fn sense(p: &StepParams, w: &WorldHeader, cells: &[u32], game: &Game, robots: &[Robot], me: usize, ray_offsets: &[i32], out: &mut [i32]) {
    let t = tables();
    let k = p.team_size as usize;
    let team = me / k;
    let rb = robots[me];
    let (px, py) = (rb.x >> 6, rb.y >> 6);
    let hk = trig_index(rb.heading);
    let (hc, hs) = (t.cos[hk], t.sin[hk]);

    let mut seen = [Seen::default(); 18];
    let mut n = 0;
    let mut consider = |cx: i32, cy: i32, r: i32, class: usize| {
        let (wx, wy) = (cx - px, cy - py);
        let reach = p.range + r;
        if wx.abs() >= reach || wy.abs() >= reach || wx * wx + wy * wy >= reach * reach {
            return;
        }
        // behind the robot's lateral line by more than r: outside the 180° field of view
        if (wx * hc + wy * hs) >> DIR_SHIFT <= -r {
            return;
        }
        seen[n] = Seen { wx, wy, r, class: class as u32 };
        n += 1;
    };
    for (j, o) in robots.iter().enumerate() {
        if j != me {
            consider(o.x >> 6, o.y >> 6, p.robot_radius, if j / k == team { TEAMMATE } else { OPPONENT });
        }
    }
    consider(game.goal_x[team] >> 6, game.goal_y[team] >> 6, p.goal_radius, OWN_GOAL);
    consider(game.goal_x[1 - team] >> 6, game.goal_y[1 - team] >> 6, p.goal_radius, OPPONENT_GOAL);

    let mut best = [p.range; CLASSES * SECTORS];
    for (i, &off) in ray_offsets.iter().enumerate() {
        let dk = trig_index(rb.heading + off);
        let (dx, dy) = (t.cos[dk], t.sin[dk]);
        let sector = i / p.rays_per_sector as usize;
        let tw = march(cells, w, px, py, dx, dy, p.range);
        let slot = &mut best[WALL * SECTORS + sector];
        *slot = (*slot).min(tw);
        for s in &seen[..n] {
            if let Some(tc) = circle_hit(s.wx, s.wy, s.r, dx, dy) {
                if tc < tw {
                    let slot = &mut best[s.class as usize * SECTORS + sector];
                    *slot = (*slot).min(tc);
                }
            }
        }
    }
    for (o, &b) in out.iter_mut().zip(best.iter()) {
        *o = if b < p.range { (p.range - b) * VAL_ONE / p.range } else { 0 };
    }
}
