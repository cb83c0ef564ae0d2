//! The worlds' cells by 5 × 5 blocks, the form that the shaders' grid walk and the CPU's lane kernels
//! read (shaders/sense.wgsl `march4`, src/lanes/sense.rs `march_blocks`): one load gives the next four
//! cells of a walk whichever way it turns.

use crate::game::{Batch, WorldHeader};

/// The worlds' cells as the shaders read them (shaders/sense.wgsl `march4`, `wall_at`): four tables a
/// world, one for each quadrant a ray can walk into, (sx, sy) = (±1, ±1). The word of cell (x, y) in
/// table (sx, sy) holds the 5 × 5 block of cells (x + sx·i, y + sy·j), 0 <= i, j < 5, as bit i + 5j (1 =
/// wall; cells beyond the border count as walls). Each table lays its cells out mirrored, so that one
/// step along sx is the next word and one along sy the next row, and holds the cells a walk into its
/// quadrant can be in: 0 <= x <= width for sx = 1 (col x), -1 <= x < width for sx = -1 (col width - 1 -
/// x), likewise y. A ray then reads, with one load, the next four cells of its walk wherever it turns,
/// and moves through its table by 1 and stride whatever its direction. Table o = `[sx < 0] + 2·[sy < 0]`
/// of a world starts at `cell_offset + o·stride·(height + 1)` of the returned header, stride width + 1.
/// The words of a batch: [`block_words`].
pub fn cell_blocks(batch: &Batch) -> (Vec<WorldHeader>, Vec<u32>) {
    let mut headers = Vec::with_capacity(batch.worlds.len());
    let mut words = Vec::with_capacity(block_words(batch));
    for w in &batch.worlds {
        let (width, height) = (w.width as i32, w.height as i32);
        let wall = |x: i32, y: i32| x < -1 || y < -1 || x > width || y > height || batch.cells[w.index(x, y)] != 0;
        let first = words.len() as u32;
        for (sx, sy) in QUADRANTS {
            for row in 0..=height {
                let y = if sy > 0 { row } else { height - 1 - row };
                for col in 0..=width {
                    let x = if sx > 0 { col } else { width - 1 - col };
                    let mut b = 0u32;
                    for j in 0..5 {
                        for i in 0..5 {
                            b |= (wall(x + sx * i, y + sy * j) as u32) << (i + 5 * j);
                        }
                    }
                    words.push(b);
                }
            }
        }
        headers.push(WorldHeader { width: w.width, height: w.height, cell_offset: first, stride: w.width + 1 });
    }
    (headers, words)
}

/// The quadrants of [`cell_blocks`]' tables, in order.
pub const QUADRANTS: [(i32, i32); 4] = [(1, 1), (-1, 1), (1, -1), (-1, -1)];

/// The words of a batch's [`cell_blocks`]: 4 · (width + 1) · (height + 1) per world.
pub fn block_words(batch: &Batch) -> usize {
    batch.worlds.iter().map(|w| 4 * (w.width as usize + 1) * (w.height as usize + 1)).sum()
}

/// A batch of one game over the eight worlds of a run (the training worlds and the evaluation
/// world), for the tests of the block tables.
#[cfg(test)]
pub(crate) fn eight_worlds_batch() -> Batch {
    let mut worlds = crate::world::training_worlds();
    worlds.push(crate::world::evaluation_world());
    let specs = [crate::game::GameSpec {
        world: 2,
        start_seed: 1,
        red: crate::game::Controller::Kb,
        green: crate::game::Controller::Idle,
    }];
    Batch::new(&crate::config::Config::default().validated().unwrap(), &worlds, &specs).unwrap()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_cell_block_holds_the_walls_of_the_five_by_five_cells_from_it() {
        let batch = eight_worlds_batch();
        let (headers, words) = cell_blocks(&batch);
        assert_eq!(words.len(), block_words(&batch));
        let mut seen = vec![false; words.len()];
        for (w, h) in batch.worlds.iter().zip(&headers) {
            let (width, height) = (w.width as i32, w.height as i32);
            let wall = |x: i32, y: i32| {
                !(-1..=width).contains(&x) || !(-1..=height).contains(&y) || batch.cells[w.index(x, y)] != 0
            };
            for (o, (sx, sy)) in QUADRANTS.into_iter().enumerate() {
                // the cells a walk into the quadrant can be in, and shaders/sense.wgsl `block_at`'s index
                let (xs, ys) = (
                    if sx > 0 { 0..=width } else { -1..=width - 1 },
                    if sy > 0 { 0..=height } else { -1..=height - 1 },
                );
                let at = |x: i32, y: i32| {
                    let s = h.stride as i32;
                    let (col, row) = (if sx > 0 { x } else { width - 1 - x }, if sy > 0 { y } else { height - 1 - y });
                    (h.cell_offset as i32 + o as i32 * s * (height + 1) + col + row * s) as usize
                };
                for y in ys.clone() {
                    for x in xs.clone() {
                        for (i, j) in (0..5).flat_map(|j| (0..5).map(move |i| (i, j))) {
                            assert_eq!(
                                words[at(x, y)] >> (i + 5 * j) & 1 == 1,
                                wall(x + sx * i, y + sy * j),
                                "world {width}×{height}, table {o}, block ({x}, {y}), cell ({i}, {j})"
                            );
                        }
                        // a step along the quadrant's x is the next word, along its y the next row
                        if xs.contains(&(x + sx)) {
                            assert_eq!(at(x + sx, y), at(x, y) + 1);
                        }
                        if ys.contains(&(y + sy)) {
                            assert_eq!(at(x, y + sy), at(x, y) + h.stride as usize);
                        }
                        assert!(!seen[at(x, y)], "two cells at word {}", at(x, y));
                        seen[at(x, y)] = true;
                    }
                }
            }
        }
        assert!(seen.iter().all(|&s| s), "words no cell uses");
        // shaders/sense.wgsl `wall_at`: bit 0 of cell (x, y)'s block in table [x < 0] + 2·[y < 0] is the
        // cell, for every cell a robot, a move or a ray can be in
        for (w, h) in batch.worlds.iter().zip(&headers) {
            let (width, height, s) = (w.width as i32, w.height as i32, h.stride as i32);
            for y in -1..=height {
                for x in -1..=width {
                    let (col, row) = (if x < 0 { width - 1 - x } else { x }, if y < 0 { height - 1 - y } else { y });
                    let o = (x < 0) as i32 + 2 * (y < 0) as i32;
                    let at = (h.cell_offset as i32 + o * s * (height + 1) + col + row * s) as usize;
                    assert_eq!(words[at] & 1, batch.cells[w.index(x, y)], "world {width}×{height}, cell ({x}, {y})");
                }
            }
        }
    }
}
