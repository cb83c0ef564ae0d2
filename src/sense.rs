//! The emulated video range finder (docs/DESIGN.md, "Sensing"): rays marched through the grid in integer arithmetic,
//! circle hits for robots and goals, 5 classes × 30 sectors of proximity readings.
//!
//! Formats: ray origins and distances Q10, directions Q14 (from the shared table), readings Q12.

use crate::fixed::ck::{add, mul, shl, sub};
use crate::fixed::{isqrt, tables, trig_index, DIR_SHIFT, GEO_ONE, GEO_SHIFT};
use crate::layout::{self, Game, Robot, StepParams, WorldHeader};

// the layout's constants as indices
pub const SECTORS: usize = layout::SECTORS as usize;
pub const CLASSES: usize = layout::CLASSES as usize;
pub const WALL: usize = layout::WALL as usize;
pub const TEAMMATE: usize = layout::TEAMMATE as usize;
pub const OPPONENT: usize = layout::OPPONENT as usize;
pub const OWN_GOAL: usize = layout::OWN_GOAL as usize;
pub const OPPONENT_GOAL: usize = layout::OPPONENT_GOAL as usize;
pub const CLASS_NAMES: [&str; CLASSES] = ["wall", "teammate", "opponent", "own goal", "opponent goal"];

/// Distance (Q10) from `(px, py)` along direction `(dx, dy)` (Q14) to the first wall, or `range` if
/// none is nearer. An exact grid walk without division in the loop: the next boundary crossed is the
/// axis with the smaller `s / |d|`, compared as `sx·|dy| <= sy·|dx|` (ties go to x). Bounds: `s` <=
/// range + 1024 <= 31·1024, so `s · 16384 < 2^30`. The walk moves an index through the packed cells; the
/// wall border stops every ray inside the array.
#[inline]
pub fn march(cells: &[u32], w: &WorldHeader, px: i32, py: i32, dx: i32, dy: i32, range: i32) -> i32 {
    let (cx, cy) = (px >> GEO_SHIFT, py >> GEO_SHIFT);
    let (ax, ay) = (dx.abs(), dy.abs());
    let (step_x, step_y) = (dx.signum() as isize, dy.signum() as isize * w.stride as isize);
    let mut at = w.index(cx, cy) as isize;
    let mut sx = if dx > 0 { ((cx + 1) << GEO_SHIFT) - px } else { px - (cx << GEO_SHIFT) };
    let mut sy = if dy > 0 { ((cy + 1) << GEO_SHIFT) - py } else { py - (cy << GEO_SHIFT) };
    // a crossing at s along an axis lies beyond the range when s / |d| >= range, i.e. s·2^14 >= range·|d|
    let (lim_x, lim_y) = (mul(range, ax), mul(range, ay));
    loop {
        let take_x = ax != 0 && (ay == 0 || mul(sx, ay) <= mul(sy, ax));
        if take_x {
            if shl(sx, DIR_SHIFT) >= lim_x {
                return range;
            }
            at += step_x;
            if cells[at as usize] != 0 {
                return shl(sx, DIR_SHIFT) / ax;
            }
            sx += GEO_ONE;
        } else {
            if shl(sy, DIR_SHIFT) >= lim_y {
                return range;
            }
            at += step_y;
            if cells[at as usize] != 0 {
                return shl(sy, DIR_SHIFT) / ay;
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
    let b = add(mul(wx, dx), mul(wy, dy)) >> DIR_SHIFT;
    if b <= 0 {
        return None;
    }
    let cr = sub(mul(wx, dy), mul(wy, dx)) >> DIR_SHIFT;
    if cr.abs() >= r {
        return None;
    }
    Some((b - isqrt(sub(mul(r, r), mul(cr, cr)))).max(0))
}

/// A circle that may be seen: position relative to the robot (Q10), radius, class.
#[derive(Clone, Copy, Default)]
pub struct Seen {
    pub wx: i32,
    pub wy: i32,
    pub r: i32,
    pub class: u32,
}

/// The circles robot `me` (at `(px, py)`, Q10, heading direction `(hc, hs)`, Q14) may see: the other
/// robots, then its own goal and the opponents', less those out of range or behind it (outside the
/// 180° field of view by more than their radius). Returns them and their count.
#[inline(always)]
pub fn seen_circles(p: &StepParams, game: &Game, robots: &[Robot], me: usize, hc: i32, hs: i32) -> ([Seen; 18], usize) {
    let k = p.team_size as usize;
    let team = me / k;
    let (px, py) = (robots[me].x >> 6, robots[me].y >> 6);
    let mut seen = [Seen::default(); 18];
    let mut n = 0;
    // a function marked to inline rather than a closure: LLVM inlined the closure into the lane
    // kernels or not depending on how the crate's code fell into codegen units (not inlined, the CPU
    // backend ran 9 % more instructions)
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn consider(
        seen: &mut [Seen; 18],
        n: &mut usize,
        p: &StepParams,
        (px, py): (i32, i32),
        (hc, hs): (i32, i32),
        cx: i32,
        cy: i32,
        r: i32,
        class: usize,
    ) {
        let (wx, wy) = (cx - px, cy - py);
        let reach = p.range + r;
        if wx.abs() >= reach || wy.abs() >= reach || add(mul(wx, wx), mul(wy, wy)) >= mul(reach, reach) {
            return;
        }
        if add(mul(wx, hc), mul(wy, hs)) >> DIR_SHIFT <= -r {
            return;
        }
        seen[*n] = Seen { wx, wy, r, class: class as u32 };
        *n += 1;
    }
    let (at, dir) = ((px, py), (hc, hs));
    for (j, o) in robots.iter().enumerate() {
        if j != me {
            let class = if j / k == team { TEAMMATE } else { OPPONENT };
            consider(&mut seen, &mut n, p, at, dir, o.x >> 6, o.y >> 6, p.robot_radius, class);
        }
    }
    let (own, opp) = (team, 1 - team);
    consider(&mut seen, &mut n, p, at, dir, game.goal_x[own] >> 6, game.goal_y[own] >> 6, p.goal_radius, OWN_GOAL);
    consider(&mut seen, &mut n, p, at, dir, game.goal_x[opp] >> 6, game.goal_y[opp] >> 6, p.goal_radius, OPPONENT_GOAL);
    (seen, n)
}

/// Approximate `atan2(y, x)` in binary-angle units (65536 per turn), error below 0.3°. Used only to
/// choose where to start looking for the rays that meet a circle, never for a result.
pub fn approx_atan2(y: i32, x: i32) -> i32 {
    if x == 0 && y == 0 {
        return 0;
    }
    let (ax, ay) = (x.abs(), y.abs());
    let (mn, mx) = (ax.min(ay), ax.max(ay));
    let z = (mn << 12) / mx; // Q12 in [0, 4096]; mn < 2^15 here
                             // atan(z) ≈ (π/4)·z + 0.273·z·(1 - z) radians, in binary units
    let a = ((8192 * z) >> 12) + ((2848 * ((z * (4096 - z)) >> 12)) >> 12);
    let a = if ay > ax { 16384 - a } else { a };
    let a = if x < 0 { 32768 - a } else { a };
    if y < 0 {
        -a
    } else {
        a
    }
}

/// Binary angle units per radian (65536 / 2π), and the margin of [`group_window`] in those units.
const RAD_UNITS: f32 = 10430.378;
pub const WINDOW_MARGIN: f32 = 64.0;

/// The rays (as a real interval of ray indices, of `n_rays`) that may meet a circle of radius `r` at
/// `(wx, wy)` from a robot whose heading's direction (Q14, from the table) is `(hc, hs)`, or `None` when
/// it may meet any (a circle within r + 1 of the robot). A ray meets the circle only if its direction's
/// angle from the centre is below asin((r + 1) / |w|), and each ray's direction is within 17 binary
/// units of heading + offset (table rounding of both); the estimate (a polynomial atan2, an upper bound
/// of asin, in f32) is off by far less than its margin of 64 units. Proof: docs/NUMERICS.md.
pub fn ray_window(wx: i32, wy: i32, r: i32, hc: i32, hs: i32, n_rays: u32) -> Option<(f32, f32)> {
    let (fx, fy) = (wx as f32, wy as f32);
    let (fc, fs) = (hc as f32, hs as f32);
    // the centre in the robot's frame (scaled by |heading| ≈ 2^14)
    let u = fx * fc + fy * fs;
    let v = fy * fc - fx * fs;
    // atan2(v, u): a degree-9 odd polynomial for atan on [0, 1] (error below 1e-5 rad), by octant
    let (au, av) = (u.abs(), v.abs());
    let z = au.min(av) / au.max(av).max(1.0);
    let z2 = z * z;
    let mut a = z * (0.999866 + z2 * (-0.3302995 + z2 * (0.180141 + z2 * (-0.0851330 + z2 * 0.0208351))));
    if av > au {
        a = 1.5707964 - a;
    }
    if u < 0.0 {
        a = std::f32::consts::PI - a;
    }
    if v < 0.0 {
        a = -a;
    }
    // sin of the largest angle: asin(x) <= x + (π/2 - 1)·x³ on [0, 1]
    let sn = (r + 1) as f32 / (fx * fx + fy * fy).max(1.0).sqrt();
    let half = (sn + 0.5707964 * sn * sn * sn) * RAD_UNITS + WINDOW_MARGIN;
    // ray i's nominal offset is (2i + 1)·2^14 / n - 2^14 (less up to 1)
    let at = (a * RAD_UNITS + 16384.0) * (n_rays as f32 / 32768.0) - 0.5;
    let span = half * (n_rays as f32 / 32768.0);
    (sn < 1.0).then_some((at - span, at + span))
}

/// The groups of four rays (bit g: rays 4g to 4g + 3) that hold a ray of [`ray_window`]: the circles
/// the GPU tests against a group (shaders/sense.wgsl `group_window`, the same f32 arithmetic). 0 for an
/// unseen circle (r = 0).
pub fn group_window(wx: i32, wy: i32, r: i32, hc: i32, hs: i32, n_rays: u32) -> u32 {
    let all = (2u32 << ((n_rays - 1) >> 2)) - 1;
    let last = (n_rays - 1) as f32;
    let m = match ray_window(wx, wy, r, hc, hs, n_rays) {
        None => all,
        Some((lo, hi)) => {
            let (lo, hi) = ((lo.floor().clamp(0.0, last) as u32) >> 2, (hi.ceil().clamp(0.0, last) as u32) >> 2);
            (2u32 << hi) - (1u32 << lo)
        }
    };
    if r == 0 {
        0
    } else {
        m
    }
}

/// Which rays `sense_with` tests against each circle; all three give the same readings (tested).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CircleRays {
    /// Every ray.
    All,
    /// The run of rays around the circle's bearing, found from an estimate and extended until a ray
    /// misses: the fewest tests, the CPU's choice.
    Runs,
    /// The rays of the groups in the circle's [`group_window`]: the GPU's choice, where a SIMD lane
    /// tests one circle at a time per group of four rays, as long as any lane has one left.
    Windows,
}

/// The fan of rays of one robot: per ray its direction and the distance to the first wall.
struct Fan {
    dirs: [(i32, i32); MAX_RAYS],
    wall: [i32; MAX_RAYS],
    n: usize,
}

pub const MAX_RAYS: usize = layout::MAX_RAYS as usize;

/// Fill `out[..150]` with robot `me`'s readings, `out[class * 30 + sector]` = (R - t)/R in Q12 for the
/// nearest hit of that class over the sector's rays, 0 if none. Walls occlude robots and goals; robots
/// do not occlude each other. Circles out of range or behind the robot are culled first; for the rest
/// only the rays near the circle's bearing are tested ([`CircleRays::Runs`]).
#[allow(clippy::too_many_arguments)]
pub fn sense(
    p: &StepParams,
    w: &WorldHeader,
    cells: &[u32],
    game: &Game,
    robots: &[Robot],
    me: usize,
    ray_offsets: &[i32],
    out: &mut [i32],
) {
    sense_with(p, w, cells, game, robots, me, ray_offsets, out, CircleRays::Runs)
}

/// [`sense`] with a choice of the rays tested against each circle (the same readings whichever).
#[allow(clippy::too_many_arguments)]
pub fn sense_with(
    p: &StepParams,
    w: &WorldHeader,
    cells: &[u32],
    game: &Game,
    robots: &[Robot],
    me: usize,
    ray_offsets: &[i32],
    out: &mut [i32],
    rays: CircleRays,
) {
    let t = tables();
    let rb = robots[me];
    let (px, py) = (rb.x >> 6, rb.y >> 6);
    let hk = trig_index(rb.heading);
    let (hc, hs) = (t.cos[hk], t.sin[hk]);

    let (seen, n) = seen_circles(p, game, robots, me, hc, hs);

    let mut best = [p.range; CLASSES * SECTORS];
    let rps = p.rays_per_sector as usize;
    let mut fan = Fan { dirs: [(0, 0); MAX_RAYS], wall: [0; MAX_RAYS], n: ray_offsets.len() };
    for (i, &off) in ray_offsets.iter().enumerate() {
        let dk = trig_index(rb.heading + off);
        let (dx, dy) = (t.cos[dk], t.sin[dk]);
        let tw = march(cells, w, px, py, dx, dy, p.range);
        fan.dirs[i] = (dx, dy);
        fan.wall[i] = tw;
        let slot = &mut best[WALL * SECTORS + i / rps];
        *slot = (*slot).min(tw);
    }
    for s in &seen[..n] {
        let mut record = |i: usize, tc: i32| {
            if tc < fan.wall[i] {
                let slot = &mut best[s.class as usize * SECTORS + i / rps];
                *slot = (*slot).min(tc);
            }
        };
        let hit = |i: usize| circle_hit(s.wx, s.wy, s.r, fan.dirs[i].0, fan.dirs[i].1);
        if rays != CircleRays::Runs {
            let groups =
                if rays == CircleRays::All { u32::MAX } else { group_window(s.wx, s.wy, s.r, hc, hs, fan.n as u32) };
            for i in (0..fan.n).filter(|i| groups >> (i / 4) & 1 != 0) {
                if let Some(tc) = hit(i) {
                    record(i, tc);
                }
            }
            continue;
        }
        // The rays that meet a circle form one run of consecutive rays around its bearing (the ray angles
        // grow with the index, far more than table rounding moves them). Find one ray of the run near the
        // estimated bearing, then extend the run both ways until a ray misses.
        let bearing = approx_atan2(s.wy, s.wx) - rb.heading;
        let rel = ((bearing + 32768) & 0xffff) - 32768; // relative to the heading, in -32768..32768
        let c = (((rel + 16384) as i64 * fan.n as i64) >> 15).clamp(0, fan.n as i64 - 1) as usize;
        let first = (c.saturating_sub(2)..=(c + 2).min(fan.n - 1)).find_map(|i| hit(i).map(|tc| (i, tc)));
        if let Some((j, tj)) = first {
            record(j, tj);
            let mut i = j;
            while i > 0 {
                match hit(i - 1) {
                    Some(tc) => record(i - 1, tc),
                    None => break,
                }
                i -= 1;
            }
            let mut i = j;
            while i + 1 < fan.n {
                match hit(i + 1) {
                    Some(tc) => record(i + 1, tc),
                    None => break,
                }
                i += 1;
            }
        }
    }
    // (R - t)/R in Q12 as a multiply by the reciprocal: (R - t) <= 30·1024 and inv_range <= 2^18, so the
    // product stays below 2^29
    for (o, &b) in out.iter_mut().zip(best.iter()) {
        *o = if b < p.range { mul(p.range - b, p.inv_range) >> 16 } else { 0 };
    }
}
