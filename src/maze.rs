//! Generated mazes like world 7: as many training layouts as a run wants (`coevolution.generated_mazes`),
//! and with `coevolution.maze_shapes = "varied"` mazes of other sizes and room sizes ([`generate_varied`]).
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
const STREAM_VARIED: u64 = 0x5641_5259;

/// The lattice a maze is drawn on: `rooms_x` × `rooms_y` rooms of `room` × `room` free cells, each
/// with a wall line of one cell on its right and lower side (none against the border), so the world is
/// `(room + 1) · rooms_x` × `(room + 1) · rooms_y`; a wall left standing besides the spanning tree is
/// opened with chance `loops`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lattice {
    pub rooms_x: usize,
    pub rooms_y: usize,
    pub room: usize,
    pub loops: f64,
}

/// World 7's lattice.
pub const WORLD_7: Lattice = Lattice { rooms_x: ROOMS_X, rooms_y: ROOMS_Y, room: 2, loops: LOOP_CHANCE };

/// The generated maze of `seed`, named `gen-<seed as 16 hex digits>`.
pub fn generate(seed: u64) -> World {
    let mut rng = Rng::new(seed, STREAM_MAZE);
    let held_out = held_out();
    loop {
        let cells = draw(&mut rng, WORLD_7);
        let walls = cells.iter().filter(|&&c| c != 0).count();
        if WALL_CELLS.contains(&walls) && !held_out.iter().any(|w| w.cells == cells) {
            return World { name: name(seed), width: WIDTH, height: HEIGHT, cells };
        }
    }
}

/// Sides of a varied maze: 18 to 48 cells across, 14 to 32 down (world 7 is 24 × 18, the unseen
/// worlds 36 × 27 and 48 × 32).
pub const VARIED_WIDTH: std::ops::RangeInclusive<usize> = 18..=48;
pub const VARIED_HEIGHT: std::ops::RangeInclusive<usize> = 14..=32;

/// The varied maze of `seed`, named `genv-<seed as 16 hex digits>`: a lattice of rooms 2 to 5 cells
/// wide (room and wall lines as world 7's), as many as fit a size drawn from [`VARIED_WIDTH`] ×
/// [`VARIED_HEIGHT`], walls beside the spanning tree opened with chance 0.2 to 0.8 (at the top, open
/// halls with pillars where wall lines meet). Never one of the worlds kept for testing.
pub fn generate_varied(seed: u64) -> World {
    let mut rng = Rng::new(seed, STREAM_VARIED);
    let held_out = held_out();
    loop {
        let room = 2 + rng.below(4) as usize;
        let span = |r: &std::ops::RangeInclusive<usize>| (r.start().div_ceil(room + 1), r.end() / (room + 1));
        let ((x0, x1), (y0, y1)) = (span(&VARIED_WIDTH), span(&VARIED_HEIGHT));
        let rooms_x = x0 + rng.below((x1 - x0 + 1) as u64) as usize;
        let rooms_y = y0 + rng.below((y1 - y0 + 1) as u64) as usize;
        let loops = 0.2 + 0.1 * rng.below(7) as f64;
        let lattice = Lattice { rooms_x, rooms_y, room, loops };
        let cells = draw(&mut rng, lattice);
        let (width, height) = ((room + 1) * rooms_x, (room + 1) * rooms_y);
        if !held_out.iter().any(|w| w.cells == cells && w.width == width) {
            return World { name: format!("genv-{seed:016x}"), width, height, cells };
        }
    }
}

/// A generated maze of the shape `varied` says: [`generate_varied`] or world 7's [`generate`].
pub fn generate_shaped(seed: u64, varied: bool) -> World {
    if varied {
        generate_varied(seed)
    } else {
        generate(seed)
    }
}

pub fn name(seed: u64) -> String {
    format!("gen-{seed:016x}")
}

/// A world named as [`generate`] or [`generate_varied`] name theirs: regenerated from the seed in its
/// name (`gen-0123…`, `genv-0123…`), or None.
pub fn from_name(name: &str) -> Option<World> {
    let (hex, varied) = match name.strip_prefix("genv-") {
        Some(h) => (h, true),
        None => (name.strip_prefix("gen-")?, false),
    };
    if hex.len() != 16 {
        return None;
    }
    u64::from_str_radix(hex, 16).ok().map(|s| generate_shaped(s, varied))
}

/// The worlds kept for testing, which no generated maze may equal (parsed once).
fn held_out() -> &'static [World] {
    static HELD_OUT: std::sync::OnceLock<Vec<World>> = std::sync::OnceLock::new();
    HELD_OUT.get_or_init(|| {
        let mut v = vec![crate::world::evaluation_world()];
        let files = [
            ("unseen-maze", include_str!("../worlds/unseen-maze.txt")),
            ("unseen-maze-large", include_str!("../worlds/unseen-maze-large.txt")),
            ("unseen-halls", include_str!("../worlds/unseen-halls.txt")),
        ];
        for (name, text) in files {
            v.extend(World::parse(text.as_bytes(), name, name).ok());
        }
        v
    })
}

/// One candidate on lattice `l`: a spanning tree of the rooms, loops opened, walls drawn into cells.
fn draw(rng: &mut Rng, l: Lattice) -> Vec<u8> {
    let (rooms_x, rooms_y, p) = (l.rooms_x, l.rooms_y, l.room + 1);
    let (width, height) = (p * rooms_x, p * rooms_y);
    // edges between rooms: (room a, room b, horizontal neighbour?)
    let room = |x: usize, y: usize| y * rooms_x + x;
    let mut edges: Vec<(usize, usize, bool)> = Vec::new();
    for y in 0..rooms_y {
        for x in 0..rooms_x {
            if x + 1 < rooms_x {
                edges.push((room(x, y), room(x + 1, y), true));
            }
            if y + 1 < rooms_y {
                edges.push((room(x, y), room(x, y + 1), false));
            }
        }
    }
    // Fisher–Yates, then Kruskal with a union-find
    for i in (1..edges.len()).rev() {
        let j = rng.below(i as u64 + 1) as usize;
        edges.swap(i, j);
    }
    let mut parent: Vec<usize> = (0..rooms_x * rooms_y).collect();
    fn root(p: &mut [usize], mut i: usize) -> usize {
        while p[i] != i {
            p[i] = p[p[i]];
            i = p[i];
        }
        i
    }
    let mut cells = vec![0u8; width * height];
    let mut wall = |x: usize, y: usize| cells[y * width + x] = 1;
    for &(a, b, horizontal) in &edges {
        let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
        let open = if ra != rb {
            parent[ra] = rb;
            true
        } else {
            rng.chance(l.loops)
        };
        if open {
            continue;
        }
        let (x, y) = (a % rooms_x, a / rooms_x);
        // a wall segment and the two junction cells at its ends (a junction on the border is skipped);
        // world 7's lattice has p = 3
        if horizontal {
            // between room (x, y) and (x + 1, y): column p·x + p − 1, rows p·y − 1 ..= p·y + p − 1
            let cx = p * x + p - 1;
            for yy in (p * y).saturating_sub(1)..=(p * y + p - 1).min(height - 1) {
                wall(cx, yy);
            }
        } else {
            // between room (x, y) and (x, y + 1): row p·y + p − 1, columns p·x − 1 ..= p·x + p − 1
            let cy = p * y + p - 1;
            for xx in (p * x).saturating_sub(1)..=(p * x + p - 1).min(width - 1) {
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
    fn varied_mazes_are_valid_connected_of_many_shapes_and_a_function_of_their_seed() {
        let mut sizes = std::collections::HashSet::new();
        for seed in 0..200u64 {
            let w = generate_varied(seed);
            validate(&w).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
            assert!(VARIED_WIDTH.contains(&w.width) && VARIED_HEIGHT.contains(&w.height), "{}", w.name);
            // every free cell reachable (World::parse checks it), so every room is
            assert_eq!(generate_varied(seed), w);
            assert_eq!(from_name(&w.name), Some(w.clone()));
            assert!(held_out().iter().all(|h| h.cells != w.cells));
            sizes.insert((w.width, w.height));
        }
        assert!(sizes.len() >= 30, "only {} sizes in 200 mazes", sizes.len());
        // the lattice of world 7, drawn by the general code, is world 7's family
        assert_eq!(generate(3).width, 24);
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
