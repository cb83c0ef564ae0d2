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
/// src/backend/gpu/port.rs `march_blocks`, its one-ray port, tested against the reference).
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
    let (five, four) = (V::splat(5), V::splat(4));
    let open = |blk: V, b: V| V::and_bits(blk.shr_logical(b), one).eq(zero);
    let mut blk = V::gather(blocks, at);
    let (kx, ky) = skip_free(blocks, &mut blk, Walk { at, stride, within, ax, ay, sx0, sy0 });
    let (mut left, mut kx) = (within.sub(kx).sub(ky), kx);
    at = at.add(kx).add(ky.mul(V::splat(stride)));
    let sx = sx0.add(kx.shl(10));
    let mut e = V::select(ax.eq(zero), one, sx.mul(ay).sub(sy0.add(ky.shl(10)).mul(ax)));
    let mut b;
    loop {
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
        blk = V::gather(blocks, at);
    }
    let ky = within.sub(left).sub(kx);
    let xl = sx0.add(kx.sub(one).shl(10));
    let yl = sy0.add(ky.sub(one).shl(10));
    let last_x = V::and(kx.gt(zero), V::or(ky.eq(zero), xl.mul(ay).gt(yl.mul(ax))));
    let s = V::select(last_x, xl, yl).max(zero);
    let a = V::select(last_x, ax, ay).max(one);
    V::select(open(blk, b), r, V::div_f64(s.shl(DIR_SHIFT), a))
}

/// A lane walk's start: its first cell's word in its quadrant's table, the table's stride, the
/// crossings within range, |dx|, |dy| (Q14) and the distances to the first crossings (Q10).
struct Walk<V> {
    at: V,
    stride: i32,
    within: V,
    ax: V,
    ay: V,
    sx0: V,
    sy0: V,
}

/// The walk's first crossings through free space, taken without loading a cell: the counts (kx, ky)
/// of x and y crossings after which the step-by-step walk would stand at a cell it can then go on
/// from, with `blk` that cell's word. Where the walk stands in a cell whose open square
/// ([`crate::blocks::free_squares`]) has side k >= 3, the lane jumps along its major axis (x where
/// |dx| >= |dy|) to just before that axis's crossing number c + k - 2 (c its crossings so far), and
/// counts the other axis's crossings before it: for x, ky = #{j : (sy0 + 1024j)·|dx| < sx·|dy|}, sx =
/// sx0 + 1024·(c + k - 2) (the walk takes x first at a tie), for y, kx = #{i : (sx0 + 1024i)·|dy| <=
/// sy·|dx|}. Between the two states the walk moves at most k - 1 cells along each axis (the minor
/// axis's crossings are at least as far apart as the major's), so it stays in the square; a lane
/// whose count would leave it (a start on a cell's edge) stops skipping, as does one at the range's
/// end, which then ends open, as the walk would. Repeated while some lane jumps.
/// Bounds: c + k - 2 is capped at `within` (<= 62), so sx < 2^16 and sx·|dy| < 2^30; the
/// quotients are [`I32s::div_f64`]'s.
#[inline(always)]
fn skip_free<V: I32s>(blocks: &[i32], blk: &mut V, w: Walk<V>) -> (V, V) {
    let (zero, one, two) = (V::splat(0), V::splat(1), V::splat(2));
    let major_x = V::and_not(zero.eq(zero), w.ay.gt(w.ax));
    let (mut kx, mut ky) = (zero, zero);
    let mut skipping = w.within.gt(zero);
    loop {
        let side = blk.shr(crate::blocks::SQUARE_SHIFT);
        let go = V::and(skipping, side.gt(two));
        if !V::any(go) {
            return (kx, ky);
        }
        let ahead = side.sub(two);
        // along x: just before x crossing c + k - 2, the y crossings before it
        let kxa = kx.add(ahead).min(w.within);
        let n = w.sx0.add(kxa.shl(10)).mul(w.ay).sub(w.sy0.mul(w.ax));
        let kya = V::select(n.gt(zero), V::div_f64(n.sub(one).shr(10), w.ax.max(one)).add(one), zero);
        // along y: just before y crossing c + k - 2, the x crossings at or before it (none if dx = 0)
        let kyb = ky.add(ahead).min(w.within);
        let m = w.sy0.add(kyb.shl(10)).mul(w.ax).sub(w.sx0.mul(w.ay));
        let counts = V::and(w.ax.gt(zero), m.gt(V::splat(-1)));
        let kxb = V::select(counts, V::div_f64(m.shr(10), w.ay.max(one)).add(one), zero);
        let (kxn, kyn) = (V::select(major_x, kxa, kxb), V::select(major_x, kya, kyb));
        let inside = V::and(side.gt(kxn.sub(kx)), side.gt(kyn.sub(ky)));
        skipping = V::and(go, inside);
        kx = V::select(skipping, kxn, kx);
        ky = V::select(skipping, kyn, ky);
        skipping = V::and(skipping, w.within.gt(kx.add(ky)));
        *blk = V::gather(blocks, w.at.add(kx).add(ky.mul(V::splat(w.stride))));
    }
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
    use super::march_blocks;
    use crate::config::Config;
    use crate::fixed::{isqrt, tables};
    use crate::game::{Batch, Controller, GameSpec};
    use crate::lanes::vector::{I32s, Portable};
    use crate::lanes::LaneTables;
    use crate::rng::Rng;
    use crate::world::World;

    fn isqrt_f64(v: i32) -> i32 {
        Portable::<1>::sqrt_f64(Portable([v])).0[0]
    }

    /// The lane walk at width `W` for the rays `(dx, dy)[..]` from one point.
    fn lane_walk<const W: usize>(lt: &LaneTables, world: usize, p: (i32, i32), d: &[(i32, i32)], range: i32) -> Vec<i32> {
        let words: &[i32] = bytemuck::cast_slice(&lt.words);
        let mut out = Vec::new();
        for c in d.chunks(W) {
            let mut lanes = [c[c.len() - 1]; W];
            lanes[..c.len()].copy_from_slice(c);
            let (dx, dy) = (Portable(lanes.map(|d| d.0)), Portable(lanes.map(|d| d.1)));
            out.extend_from_slice(&march_blocks(words, &lt.worlds[world], p.0, p.1, dx, dy, range).0[..c.len()]);
        }
        out
    }

    #[test]
    fn the_lane_walk_with_its_free_space_jumps_gives_the_reference_distance() {
        let cfg = Config::default();
        let mut worlds = crate::world::training_worlds();
        worlds.push(crate::world::evaluation_world());
        worlds.extend((0..3).map(crate::maze::generate));
        // open rooms, where the walks jump furthest: 24 × 18 and the largest side, empty, and one pillar
        let room = |w: usize, h: usize, pillar: bool| {
            let rows: Vec<String> = (0..h)
                .map(|y| (0..w).map(|x| if pillar && (x, y) == (w / 2, h / 2) { '#' } else { '.' }).collect())
                .collect();
            World::parse(rows.join("\n").as_bytes(), "room", "room").unwrap()
        };
        worlds.extend([room(24, 18, false), room(256, 40, false), room(40, 40, true)]);
        let specs: Vec<GameSpec> = (0..worlds.len())
            .map(|i| GameSpec { world: i, start_seed: i as u64, red: Controller::Kb, green: Controller::Kb })
            .collect();
        let batch = Batch::new(&cfg.validated().unwrap(), &worlds, &specs).unwrap();
        let lt = LaneTables::of(&batch);
        let t = tables();
        let mut rng = Rng::new(5, 0x534b4950);
        let (mut rays, mut jumped) = (0, 0);
        for (wi, world) in worlds.iter().enumerate() {
            let free: Vec<(usize, usize)> = world.free_cells().collect();
            for n in 0..300 {
                let (x, y) = free[rng.below(free.len() as u64) as usize];
                // anywhere in the cell; on its edges, corners and quarters every few points
                let edge = [0, 1, 256, 512, 768, 1023];
                let (ox, oy) = match n % 3 {
                    0 => (edge[n / 3 % 6], edge[n / 18 % 6]),
                    _ => (rng.below(1024) as i32, rng.below(1024) as i32),
                };
                let p = (((x as i32) << 10) + ox, ((y as i32) << 10) + oy);
                // 67 directions: every axis and diagonal of the table, 16 of slopes 1/2, 1/4, 3/4 and 2/3
                // (whose crossings tie at the points above: the walk takes x first), the rest at random
                let slopes = [(8192, 16384), (4096, 16384), (12288, 16384), (8192, 12288)];
                let d: Vec<(i32, i32)> = (0..8)
                    .map(|i| (t.cos[i * 512], t.sin[i * 512]))
                    .chain(slopes.into_iter().flat_map(|(a, b)| [(a, b), (-b, a), (b, -a), (-a, -b)]))
                    .chain((24..67).map(|_| rng.below(4096) as usize).map(|k| (t.cos[k], t.sin[k])))
                    .collect();
                for range in [1 << 10, 5 << 10, cfg.step_params().range, 30 << 10] {
                    let want: Vec<i32> = d
                        .iter()
                        .map(|&(dx, dy)| crate::sense::march(&batch.cells, &batch.worlds[wi], p.0, p.1, dx, dy, range))
                        .collect();
                    let at = |got: Vec<i32>, w: usize| {
                        assert_eq!(got, want, "{} at width {w}: from {p:?}, range {range}", world.name);
                    };
                    at(lane_walk::<1>(&lt, wi, p, &d, range), 1);
                    at(lane_walk::<8>(&lt, wi, p, &d, range), 8);
                    at(lane_walk::<32>(&lt, wi, p, &d, range), 32);
                    rays += d.len();
                    let word = |x: i32, y: i32| {
                        let h = &lt.worlds[wi];
                        lt.words[(h.cell_offset as i32 + x + y * h.stride as i32) as usize]
                    };
                    jumped += (word(x as i32, y as i32) >> crate::blocks::SQUARE_SHIFT >= 3) as usize;
                }
            }
        }
        assert_eq!(rays, worlds.len() * 300 * 67 * 4);
        assert!(jumped > 2000, "the walks jumped from only {jumped} starts");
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
