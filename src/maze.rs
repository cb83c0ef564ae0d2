//! Generated mazes like world 7: as many training layouts as a run wants (`coevolution.generated_mazes`).
//!
//! World 7 and its hand-drawn layouts are 24 × 18 cells on a lattice of 8 × 6 rooms, each room 2 × 2
//! free cells with a wall line of one cell on its right and lower side (the last column and row of
//! rooms are 3 wide, against the border). A generated maze is a random spanning tree of the rooms
//! (Kruskal's algorithm on seeded edge weights), so every room is reachable, with some of the remaining
//! walls opened to make loops, drawn until its wall count lies in the range of the hand-drawn layouts
//! (94–101 wall cells). It is a function of its seed only, so a run's mazes never need storing: its
//! name carries the seed. Generated mazes are for training and selection; a maze equal to one of the
//! worlds kept for testing (`eval-maze`, the unseen mazes) is never returned.

use crate::rng::Rng;
use crate::world::World;

const ROOMS_X: usize = 8;
const ROOMS_Y: usize = 6;
pub const WIDTH: usize = 3 * ROOMS_X;
pub const HEIGHT: usize = 3 * ROOMS_Y;
/// Walls left standing besides the tree: each is opened with this probability.
const LOOP_CHANCE: f64 = 0.3;
/// Wall cells of the hand-drawn 24 × 18 mazes: 94 to 101 (07-maze … -e, eval-maze, unseen-maze).
const WALL_CELLS: std::ops::RangeInclusive<usize> = 92..=104;
const STREAM_MAZE: u64 = 0x4d415a45;

/// The generated maze of `seed`, named `gen-<seed as 16 hex digits>`.
pub fn generate(seed: u64) -> World {
    let mut rng = Rng::new(seed, STREAM_MAZE);
    let held_out = held_out();
    loop {
        let cells = draw(&mut rng);
        let walls = cells.iter().filter(|&&c| c != 0).count();
        if WALL_CELLS.contains(&walls) && !held_out.iter().any(|w| w.cells == cells) {
            return World { name: name(seed), width: WIDTH, height: HEIGHT, cells };
        }
    }
}

pub fn name(seed: u64) -> String {
    format!("gen-{seed:016x}")
}

/// A world named by [`name`]: regenerated from the seed in its name (`gen-0123…`), or None.
pub fn from_name(name: &str) -> Option<World> {
    let hex = name.strip_prefix("gen-")?;
    if hex.len() != 16 {
        return None;
    }
    u64::from_str_radix(hex, 16).ok().map(generate)
}

/// The 24 × 18 worlds kept for testing, which no generated maze may equal (parsed once).
fn held_out() -> &'static [World] {
    static HELD_OUT: std::sync::OnceLock<Vec<World>> = std::sync::OnceLock::new();
    HELD_OUT.get_or_init(|| {
        let mut v = vec![crate::world::evaluation_world()];
        let unseen = include_str!("../worlds/unseen-maze.txt");
        v.extend(World::parse(unseen.as_bytes(), "worlds/unseen-maze.txt", "unseen-maze").ok());
        v
    })
}

/// One candidate: a spanning tree of the rooms, loops opened, walls drawn into cells.
fn draw(rng: &mut Rng) -> Vec<u8> {
    // edges between rooms: (room a, room b, horizontal neighbour?)
    let room = |x: usize, y: usize| y * ROOMS_X + x;
    let mut edges: Vec<(usize, usize, bool)> = Vec::new();
    for y in 0..ROOMS_Y {
        for x in 0..ROOMS_X {
            if x + 1 < ROOMS_X {
                edges.push((room(x, y), room(x + 1, y), true));
            }
            if y + 1 < ROOMS_Y {
                edges.push((room(x, y), room(x, y + 1), false));
            }
        }
    }
    // Fisher–Yates, then Kruskal with a union-find
    for i in (1..edges.len()).rev() {
        let j = rng.below(i as u64 + 1) as usize;
        edges.swap(i, j);
    }
    let mut parent: Vec<usize> = (0..ROOMS_X * ROOMS_Y).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    let mut cells = vec![0u8; WIDTH * HEIGHT];
    let mut wall = |x: usize, y: usize| cells[y * WIDTH + x] = 1;
    for &(a, b, horizontal) in &edges {
        let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
        let open = if ra != rb {
            parent[ra] = rb;
            true
        } else {
            rng.chance(LOOP_CHANCE)
        };
        if open {
            continue;
        }
        let (x, y) = (a % ROOMS_X, a / ROOMS_X);
        // a wall segment and the two junction cells at its ends (a junction on the border is skipped)
        if horizontal {
            // between room (x, y) and (x + 1, y): column 3x + 2, rows 3y − 1 ..= 3y + 2
            let cx = 3 * x + 2;
            for yy in (3 * y).saturating_sub(1)..=(3 * y + 2).min(HEIGHT - 1) {
                wall(cx, yy);
            }
        } else {
            // between room (x, y) and (x, y + 1): row 3y + 2, columns 3x − 1 ..= 3x + 2
            let cy = 3 * y + 2;
            for xx in (3 * x).saturating_sub(1)..=(3 * x + 2).min(WIDTH - 1) {
                wall(xx, cy);
            }
        }
    }
    cells
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::WorldError;

    /// Parse-validate a generated maze: the checks every world file gets (free cells, room for goals).
    fn validate(w: &World) -> Result<World, WorldError> {
        World::parse(w.to_text().as_bytes(), &w.name, &w.name)
    }

    /// Rooms reachable from room (0, 0) through free cells, by flood fill.
    fn reachable_rooms(w: &World) -> usize {
        let mut seen = vec![false; w.cells.len()];
        let mut stack = vec![(0usize, 0usize)];
        seen[0] = true;
        while let Some((x, y)) = stack.pop() {
            let n = [(x.wrapping_sub(1), y), (x + 1, y), (x, y.wrapping_sub(1)), (x, y + 1)];
            for (nx, ny) in n {
                if nx < w.width && ny < w.height && w.cells[ny * w.width + nx] == 0 && !seen[ny * w.width + nx] {
                    seen[ny * w.width + nx] = true;
                    stack.push((nx, ny));
                }
            }
        }
        (0..ROOMS_Y)
            .flat_map(|y| (0..ROOMS_X).map(move |x| (3 * x, 3 * y)))
            .filter(|&(x, y)| seen[y * w.width + x])
            .count()
    }

    #[test]
    fn mazes_are_valid_connected_like_world_7_and_a_function_of_their_seed() {
        let seven = crate::world::maze_layouts();
        let mut distinct = std::collections::HashSet::new();
        for seed in 0..200u64 {
            let w = generate(seed);
            assert_eq!((w.width, w.height), (seven[0].width, seven[0].height));
            validate(&w).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
            assert_eq!(reachable_rooms(&w), ROOMS_X * ROOMS_Y, "seed {seed}: every room reachable");
            assert!(WALL_CELLS.contains(&w.cells.iter().filter(|&&c| c != 0).count()));
            assert_eq!(generate(seed), w, "same seed, same maze");
            assert_eq!(from_name(&w.name), Some(w.clone()));
            distinct.insert(w.cells);
        }
        assert_eq!(distinct.len(), 200, "different seeds give different mazes");
        assert_eq!(from_name("gen-xyz"), None);
        assert_eq!(from_name("07-maze"), None);
    }

    #[test]
    fn the_hand_drawn_layouts_fit_the_generators_lattice() {
        // every wall cell of 07-maze lies on a lattice line (column or row 3k + 2): the family generated
        for w in crate::world::maze_layouts() {
            for (i, &c) in w.cells.iter().enumerate() {
                let (x, y) = (i % w.width, i / w.width);
                if c != 0 {
                    assert!(x % 3 == 2 || y % 3 == 2, "{} ({x}, {y})", w.name);
                }
            }
        }
    }
}
