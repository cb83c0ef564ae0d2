//! [`crate::sense::sense`] with one ray per lane of a lane type `V` ([`super::vector::I32s`]): the
//! same readings, bit for bit (tests/lanes.rs), written once for every width. Every lane runs the
//! same instructions, so a ray's walk has no branch to mispredict, only its chunk's loop, which runs
//! as long as the chunk's longest walk.
//!
//! Two operations differ in form from the scalar reference, not in value: the hit distance `n / d`
//! (n < 2^30, 0 < d <= 2^14) is `trunc(n as f64 / d as f64)`, exact because a quotient that is not an
//! integer lies at least 1/d >= 2^-14 from one while the f64 quotient (< 2^16) is off by at most
//! 2^-37; and `isqrt(v)` (v < 2^31) is `floor(sqrt(v as f64))`, exact because sqrt(v) for a non-square
//! v lies at least 1/(2·2^16) from the next integer while the f64 root is off by at most 2^-36.
//! The tests below also check them: the root for every input below 2^22 (a circle test's are below
//! 2^18), the quotient for every divisor with numerators at and around its multiples.

use super::vector::I32s;
use super::LaneTables;
use crate::fixed::{tables, trig_index, ANGLE_BITS, DIR_SHIFT, GEO_SHIFT, TRIG_BITS, TRIG_SIZE};
use crate::layout::{Game, Robot, StepParams, WorldHeader};
use crate::sense::{ray_window, seen_circles, CLASSES, MAX_RAYS, SECTORS, WALL};

/// Ray slots, a multiple of every lane width.
pub const SLOTS: usize = MAX_RAYS.div_ceil(32) * 32;

/// [`crate::sense::march`] for a lane of rays, by blocks: shaders/sense.wgsl `march4`. The walk reads
/// a 5 × 5 block of cells at a time from its quadrant's table (`blocks` and `w` from
/// [`crate::blocks::cell_blocks`]) and takes up to four steps in it, so that it loads once per
/// four steps instead of once a step (and the lanes that stopped wait for the chunk's longest walk);
/// it counts crossings down instead of comparing distances with
/// the range, and keeps `e = sx·|dy| - sy·|dx|` as a running difference (docs/NUMERICS.md, and
/// src/backend/gpu/port/sense.rs `march_blocks`, its one-ray port, tested against the reference).
#[inline(always)]
pub fn march_blocks<V: I32s>(blocks: &[i32], w: &WorldHeader, px: i32, py: i32, dx: V, dy: V, range: i32) -> V {
    let (cx, cy) = (px >> GEO_SHIFT, py >> GEO_SHIFT);
    let (zero, one) = (V::splat(0), V::splat(1));
    let (ax, ay) = (dx.abs(), dy.abs());
    let (right, down) = (dx.gt(zero), dy.gt(zero));
    let sx0 = V::select(right, V::splat(((cx + 1) << GEO_SHIFT) - px), V::splat(px - (cx << GEO_SHIFT)));
    let sy0 = V::select(down, V::splat(((cy + 1) << GEO_SHIFT) - py), V::splat(py - (cy << GEO_SHIFT)));
    let r = V::splat(range);
    let (mx, my) = (r.mul(ax).add(V::splat(16383)).shr(14), r.mul(ay).add(V::splat(16383)).shr(14));
    let k1023 = V::splat(1023);
    let within = mx.sub(sx0).add(k1023).shr(10).max(zero).add(my.sub(sy0).add(k1023).shr(10).max(zero));
    let mut e = V::select(ax.eq(zero), one, sx0.mul(ay).sub(sy0.mul(ax)));
    let (de_x, nde_y) = (ay.shl(10), zero.sub(ax.shl(10)));
    let stride = w.stride as i32;
    // sense.wgsl `block_at`, per lane: the quadrant's table, the column and row mirrored where the
    // ray goes back
    let (back_x, back_y) = (zero.gt(dx), zero.gt(dy));
    let quadrant = V::select(back_x, one, zero).add(V::select(back_y, V::splat(2), zero));
    let col = V::select(back_x, V::splat(w.width as i32 - 1 - cx), V::splat(cx));
    let row = V::select(back_y, V::splat(w.height as i32 - 1 - cy), V::splat(cy));
    let mut at = V::splat(w.cell_offset as i32)
        .add(quadrant.mul(V::splat(stride * (w.height as i32 + 1))))
        .add(col)
        .add(row.mul(V::splat(stride)));
    let (mut left, mut kx) = (within, zero);
    let (five, four) = (V::splat(5), V::splat(4));
    let open = |blk: V, b: V| V::and_bits(blk.shr_logical(b), one).eq(zero);
    let (mut blk, mut b);
    loop {
        blk = V::gather(blocks, at);
        b = zero;
        for step in 0..4 {
            let go = V::and(open(blk, b), left.gt(V::splat(step)));
            let take_x = V::and_not(zero.eq(zero), e.gt(zero));
            b = V::select(go, b.add(V::select(take_x, one, five)), b);
            e = e.add(V::select(take_x, de_x, nde_y));
        }
        let j = b.mul(V::splat(13)).shr(6);
        kx = kx.add(b.sub(five.mul(j)));
        left = left.sub(b.sub(four.mul(j)));
        at = at.add(b).add(j.mul(V::splat(stride - 5)));
        if !V::any(V::and(open(blk, b), left.gt(zero))) {
            break;
        }
    }
    let ky = within.sub(left).sub(kx);
    let xl = sx0.add(kx.sub(one).shl(10));
    let yl = sy0.add(ky.sub(one).shl(10));
    let last_x = V::and(kx.gt(zero), V::or(ky.eq(zero), xl.mul(ay).gt(yl.mul(ax))));
    let s = V::select(last_x, xl, yl).max(zero);
    let a = V::select(last_x, ax, ay).max(one);
    V::select(open(blk, b), r, V::div_f64(s.shl(DIR_SHIFT), a))
}

/// [`crate::sense::sense`] with the rays in lanes of `V`: the same culling of circles, every ray's
/// wall walk in lanes ([`march_blocks`], over the tables `lt` made for the batch), and each seen
/// circle tested against the chunks of rays that hold a ray of its [`ray_window`] (the window the
/// GPU uses, proved to hold every ray that meets the circle).
#[inline(always)]
pub fn sense<V: I32s>(p: &StepParams, lt: &LaneTables, game: &Game, robots: &[Robot], me: usize, out: &mut [i32]) {
    let t = tables();
    let (bw, words): (&WorldHeader, &[i32]) = (&lt.worlds[game.world as usize], bytemuck::cast_slice(&lt.words));
    let rb = robots[me];
    let (px, py) = (rb.x >> 6, rb.y >> 6);
    let hk = trig_index(rb.heading);
    let (hc, hs) = (t.cos[hk], t.sin[hk]);

    let (seen, n_seen) = seen_circles(p, game, robots, me, hc, hs);

    let n = p.n_rays as usize;
    let lanes = V::N;
    let chunks = n.div_ceil(lanes);
    // per class and ray slot, the nearest hit so far (the range if none)
    let mut near = [[p.range; SLOTS]; CLASSES];
    let (mut dirs_x, mut dirs_y) = ([0i32; SLOTS], [0i32; SLOTS]);
    // trig_index per lane: the heading plus the offset, rounded to the table's 4096 directions
    let half = 1 << (ANGLE_BITS - TRIG_BITS - 1);
    let wl = V::Walk::N;
    let mask = V::Walk::splat(TRIG_SIZE as i32 - 1);
    for c in 0..n.div_ceil(wl) {
        let slots = c * wl..c * wl + wl;
        let angle = V::Walk::load(&lt.ray_slots[slots.clone()]).add(V::Walk::splat(rb.heading + half));
        let dk = V::Walk::and_bits(angle.shr(ANGLE_BITS - TRIG_BITS), mask);
        let (dx, dy) = (V::Walk::gather(&t.cos, dk), V::Walk::gather(&t.sin, dk));
        march_blocks::<V::Walk>(words, bw, px, py, dx, dy, p.range).store(&mut near[WALL][slots.clone()]);
        dx.store(&mut dirs_x[slots.clone()]);
        dy.store(&mut dirs_y[slots]);
    }
    let (zero, none) = (V::splat(0), V::splat(i32::MAX));
    for s in &seen[..n_seen] {
        let (first, end) = match ray_window(s.wx, s.wy, s.r, hc, hs, n as u32) {
            None => (0, chunks),
            Some((lo, hi)) => {
                let last = (n - 1) as f32;
                let (lo, hi) = (lo.floor().clamp(0.0, last) as usize, hi.ceil().clamp(0.0, last) as usize);
                (lo / lanes, hi / lanes + 1)
            }
        };
        let (wx, wy, r, rr) = (V::splat(s.wx), V::splat(s.wy), V::splat(s.r), V::splat(s.r * s.r));
        for c in first..end {
            let slots = c * lanes..c * lanes + lanes;
            let (dx, dy) = (V::load(&dirs_x[slots.clone()]), V::load(&dirs_y[slots.clone()]));
            let wall = V::load(&near[WALL][slots.clone()]);
            // crate::sense::circle_hit per lane
            let b = wx.mul(dx).add(wy.mul(dy)).shr(DIR_SHIFT);
            let cr = wx.mul(dy).sub(wy.mul(dx)).shr(DIR_SHIFT);
            let meets = V::and(b.gt(zero), r.gt(cr.abs()));
            let d = b.sub(V::sqrt_f64(rr.sub(cr.mul(cr)).max(zero))).max(zero);
            let seen_first = V::and(meets, wall.gt(d));
            let slot = &mut near[s.class as usize][slots];
            V::load(slot).min(V::select(seen_first, d, none)).store(slot);
        }
    }
    // sector minimum over its rays, then (R - t)/R in Q12 as in the reference
    let mut best = [p.range; CLASSES * SECTORS];
    match p.rays_per_sector {
        1 => sector_minima::<1>(&near, &mut best),
        2 => sector_minima::<2>(&near, &mut best),
        3 => sector_minima::<3>(&near, &mut best),
        _ => sector_minima::<4>(&near, &mut best),
    }
    for (o, &b) in out.iter_mut().zip(best.iter()) {
        *o = if b < p.range { ((p.range - b) * p.inv_range) >> 16 } else { 0 };
    }
}

/// Each class's sector minima over its `R` consecutive rays.
#[inline(always)]
fn sector_minima<const R: usize>(near: &[[i32; SLOTS]; CLASSES], best: &mut [i32; CLASSES * SECTORS]) {
    for (class, rays) in near.iter().enumerate() {
        for (sector, b) in best[class * SECTORS..class * SECTORS + SECTORS].iter_mut().enumerate() {
            let r: &[i32; R] = rays[sector * R..sector * R + R].try_into().expect("R rays");
            *b = r.iter().fold(*b, |m, &t| m.min(t));
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::fixed::isqrt;
    use crate::lanes::vector::{I32s, Portable};

    fn isqrt_f64(v: i32) -> i32 {
        Portable::<1>::sqrt_f64(Portable([v])).0[0]
    }

    #[test]
    fn the_f64_square_root_equals_the_bit_loop() {
        // every input a circle test can give (r < 0.5 units = 512 in Q10, so r² < 2^18) and far beyond
        for v in 0..1 << 22 {
            assert_eq!(isqrt_f64(v), isqrt(v), "{v}");
        }
        for n in [1i64 << 11, 1 << 15, 46340] {
            for v in [n * n - 1, n * n, n * n + 1] {
                let v = v.min(i32::MAX as i64) as i32;
                assert_eq!(isqrt_f64(v), isqrt(v), "{v}");
            }
        }
        assert_eq!(isqrt_f64(i32::MAX), isqrt(i32::MAX));
    }

    #[test]
    fn the_f64_quotient_equals_the_integer_one() {
        // a wall hit is (s << 14) / a with s <= 31·1024 and 0 < a <= 2^14: every divisor, with
        // numerators at, just below and just above its multiples near zero, mid-range and the top
        for d in 1..=1 << 14 {
            for q in [0i64, 1, 2, 777, 12 * 1024, 30 * 1024, (1 << 30) / d - 1] {
                for n in [q * d - 1, q * d, q * d + 1, q * d + d - 1] {
                    if (0..1 << 30).contains(&n) {
                        let (n, d) = (n as i32, d as i32);
                        assert_eq!(Portable::<1>::div_f64(Portable([n]), Portable([d])).0[0], n / d, "{n} / {d}");
                    }
                }
            }
        }
    }
}
