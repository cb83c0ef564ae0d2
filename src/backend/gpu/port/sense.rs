//! shaders/sense.wgsl on the CPU: `march4` for one ray, `exact_div` and `circle_hit4`'s root.

use crate::layout::WorldHeader;

/// shaders/sense.wgsl `march4` for one ray, operation for operation (`words` and `w` from
/// [`crate::blocks::cell_blocks`]): the distance (Q10) to the first wall along (dx, dy) from (px, py), or `range`.
pub fn march_blocks(words: &[u32], w: &WorldHeader, px: i32, py: i32, dx: i32, dy: i32, range: i32) -> i32 {
    let (cx, cy) = (px >> 10, py >> 10);
    let (ax, ay) = (dx.abs(), dy.abs());
    let sx0 = if dx > 0 { ((cx + 1) << 10) - px } else { px - (cx << 10) };
    let sy0 = if dy > 0 { ((cy + 1) << 10) - py } else { py - (cy << 10) };
    // crossings within the range, counted (docs/NUMERICS.md)
    let mx = (range * ax + 16383) >> 14;
    let my = (range * ay + 16383) >> 14;
    let within = ((mx - sx0 + 1023) >> 10).max(0) + ((my - sy0 + 1023) >> 10).max(0);
    let e0 = if ax == 0 { 1 } else { sx0 * ay - sy0 * ax };
    let (de_x, de_y) = (ay * 1024, ax * 1024);
    let stride = w.stride as i32;
    // sense.wgsl `block_at`
    let block_at = |back_x: bool, back_y: bool, x: i32, y: i32| {
        let table = w.cell_offset as i32 + (back_x as i32 + 2 * back_y as i32) * (stride * (w.height as i32 + 1));
        let col = if back_x { w.width as i32 - 1 - x } else { x };
        let row = if back_y { w.height as i32 - 1 - y } else { y };
        table + col + row * stride
    };
    let open = |blk: u32, b: i32| (blk >> b) & 1 == 0;
    let mut at = block_at(dx < 0, dy < 0, cx, cy);
    let (mut e, mut left, mut kx) = (e0, within, 0);
    // carried across passes, as the shader must (sense.wgsl `march4`)
    let mut wall = false;
    loop {
        let blk = words[at as usize];
        let mut b = 0;
        // sense.wgsl `step4`, four times
        for s in 0..4 {
            let go = open(blk, b) && left > s;
            let take_x = e <= 0;
            if go {
                b += if take_x { 1 } else { 5 };
            }
            e += if take_x { de_x } else { -de_y };
        }
        let j = (b * 13) >> 6;
        kx += b - 5 * j;
        left -= b - 4 * j;
        at += b + j * (stride - 5);
        wall |= !open(blk, b);
        if wall || left <= 0 {
            break;
        }
    }
    let k = within - left;
    let ky = k - kx;
    let xl = sx0 + (kx - 1) * 1024;
    let yl = sy0 + (ky - 1) * 1024;
    let last_x = kx > 0 && (ky == 0 || xl * ay > yl * ax);
    let s = (if last_x { xl } else { yl }).max(0);
    let a = (if last_x { ax } else { ay }).max(1);
    // sense.wgsl `exact_div` is the floor, as integer division of non-negative numbers is
    if wall {
        (s << 14) / a
    } else {
        range
    }
}

/// shaders/sense.wgsl `exact_div` for `0 <= num < 2^30`, `0 < den` and a quotient below 2^15, given
/// `quotient`, what the adapter's `f32(num) / f32(den)` gave: `i32()` (toward zero, clamped), then
/// corrected by one either way.
pub fn exact_div(quotient: f32, num: i32, den: i32) -> i32 {
    let mut q = quotient as i32;
    if q * den > num {
        q -= 1;
    }
    if (q + 1) * den <= num {
        q += 1;
    }
    q
}

/// shaders/sense.wgsl `circle_hit4`'s integer square root of `0 <= v < 2^18`, given `sum`, what the
/// adapter's `sqrt(f32(v)) + 1.5·2^23` gave: its bits less those of 1.5·2^23, corrected by one either
/// way.
pub fn root_from_sum(sum: f32, v: i32) -> i32 {
    let mut q = sum.to_bits() as i32 - 0x4B40_0000;
    if q * q > v {
        q -= 1;
    }
    if (q + 1) * (q + 1) <= v {
        q += 1;
    }
    q
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::fixed::tables;
    use crate::game::{Batch, Controller, GameSpec};
    use crate::rng::Rng;

    #[test]
    fn the_block_walk_gives_the_reference_marchs_distance_for_every_ray() {
        let cfg = Config::default();
        let mut worlds = crate::world::training_worlds();
        worlds.push(crate::world::evaluation_world());
        worlds.extend((0..4).map(crate::maze::generate));
        let specs: Vec<GameSpec> = (0..worlds.len())
            .map(|i| GameSpec { world: i, start_seed: i as u64, red: Controller::Kb, green: Controller::Kb })
            .collect();
        let batch = Batch::new(&cfg.validated().unwrap(), &worlds, &specs).unwrap();
        let (headers, words) = crate::blocks::cell_blocks(&batch);
        let t = tables();
        let mut rng = Rng::new(7, 0x4d415243);
        let mut rays = 0;
        for (wi, world) in worlds.iter().enumerate() {
            let free: Vec<(usize, usize)> = world.free_cells().collect();
            for _ in 0..4000 {
                let (x, y) = free[rng.below(free.len() as u64) as usize];
                // anywhere in the cell, its edges included; directions of the table, the axes among them
                let px = ((x as i32) << 10) + rng.below(1024) as i32;
                let py = ((y as i32) << 10) + rng.below(1024) as i32;
                let k = rng.below(t.cos.len() as u64) as usize;
                let (dx, dy) = (t.cos[k], t.sin[k]);
                for range in [1 << 10, 5 << 10, cfg.step_params().range, 30 << 10] {
                    let want = crate::sense::march(&batch.cells, &batch.worlds[wi], px, py, dx, dy, range);
                    let got = march_blocks(&words, &headers[wi], px, py, dx, dy, range);
                    assert_eq!(got, want, "{}: from ({px}, {py}) along ({dx}, {dy}), range {range}", world.name);
                    rays += 1;
                }
            }
        }
        assert_eq!(rays, worlds.len() * 4000 * 4);
    }

    /// The f32 values at `x - e` and `x + e` rounded outward (to the float at or beyond each end):
    /// the farthest an adapter may be from `x` with an error of `e`, or a little more.
    fn outward(x: f64, e: f64) -> [f32; 2] {
        let (lo, hi) = ((x - e) as f32, (x + e) as f32);
        let lo = if lo as f64 > x - e { lo.next_down() } else { lo };
        let hi = if (hi as f64) < x + e { hi.next_up() } else { hi };
        [lo, hi]
    }

    /// The gap between f32 values in the binade of `x > 0` (above a power of two, the larger one).
    fn ulp(x: f64) -> f64 {
        2f64.powi((x as f32).to_bits() as i32 / (1 << 23) - 127 - 23)
    }

    #[test]
    fn exact_div_is_the_floor_for_every_input_and_every_division_wgsl_allows() {
        // march4 divides s·2^14 by a with 0 <= s <= R + 1024 <= 31,744 (Q10, R <= 30 units) and a a
        // table direction's component, 1..=16,384; it does so only for a hit within the range, so the
        // quotient is below R < 2^15, i.e. s < 2a. Every such pair: f32(s·2^14) is exact (15
        // significant bits), f32(a) too, and WGSL allows the quotient 2.5 ULP of error either way;
        // both ends (rounded outward) give the floor, and so does everything between, as `i32()`
        // and the corrections are monotone.
        use rayon::prelude::*;
        let pairs: u64 = (1..=16_384i32)
            .into_par_iter()
            .map(|a| {
                let top = (2 * a - 1).min(31_744);
                for s in 0..=top {
                    let num = s << 14;
                    let want = num / a;
                    let exact = num as f64 / a as f64;
                    let bound = if num == 0 { 1e-30 } else { 2.5 * ulp(exact) };
                    for q in outward(exact, bound) {
                        assert_eq!(exact_div(q, num, a), want, "{num} / {a} as {q}");
                    }
                }
                top as u64 + 1
            })
            .sum();
        assert!(pairs > 250_000_000, "{pairs} pairs");
    }

    #[test]
    fn the_circle_tests_root_is_the_floor_for_every_input_and_every_sqrt_wgsl_allows() {
        // v = r² - cr² with |cr| clamped to r <= 0.49 units (502 in Q10): 0 <= v < 2^18, exact in f32.
        // WGSL's sqrt is inherited from 1 / inverseSqrt(v): 2 ULP, then 2.5 ULP, within 5·2^-23 of
        // √v relatively; adding 1.5·2^23 rounds to an integer as the adapter rounds (nearest, toward
        // zero or any way: both neighbours are tried). Every v, both ends of the root, both roundings.
        for v in 0..(1 << 18) {
            let want = crate::fixed::isqrt(v);
            let root = (v as f64).sqrt();
            let bound = if v == 0 { 1e-30 } else { 5.0 * root * 2f64.powi(-23) };
            for r in outward(root, bound) {
                let sum = r as f64 + 12_582_912.0;
                for rounded in [sum.floor() as f32, sum.ceil() as f32] {
                    assert_eq!(root_from_sum(rounded, v), want, "v {v}, root {r}, sum {rounded}");
                }
            }
        }
    }
}
