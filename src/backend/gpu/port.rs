//! CPU ports of the shader algorithms that differ from the CPU reference, one ray or lane at a time, so
//! that where the GPU disagrees with the CPU the algorithm can be checked without a GPU: each is tested
//! here equal to the reference it replaces.
//!
//! - [`march_blocks`]: shaders/sense.wgsl `march4` (one of its four rays), the grid walk by 5 × 5 blocks
//!   of cells from the quadrant tables of [`super::cell_blocks`], with the range as a count of crossings and
//!   the running difference `e`, against src/sense.rs `march`.

use crate::layout::WorldHeader;

/// shaders/sense.wgsl `march4` for one ray, operation for operation (`words` and `w` from
/// [`super::cell_blocks`]): the distance (Q10) to the first wall along (dx, dy) from (px, py), or `range`.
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
    let (mut blk, mut b);
    loop {
        blk = words[at as usize];
        b = 0;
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
        if !(open(blk, b) && left > 0) {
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
    if open(blk, b) {
        range
    } else {
        (s << 14) / a
    }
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
        let batch = Batch::new(&cfg, &worlds, &specs).unwrap();
        let (headers, words) = super::super::cell_blocks(&batch);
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
}
