//! Maze worlds: parsing and validation of the text format (docs/DESIGN.md, "Worlds").
//!
//! One character per cell of 1 unit: `#` wall, `.` free. Lines starting with `;` are comments. The
//! border is implicitly walled. Every error names `file:line:col`.

use std::path::{Path, PathBuf};

pub const MIN_SIDE: usize = 6;
pub const MAX_SIDE: usize = 256;
/// Free cells a world needs at least: two goals and two full teams of the largest size (8).
pub const MIN_FREE_CELLS: usize = 2 + 2 * crate::layout::MAX_TEAM_SIZE as usize;

/// A parse or validation error, displayed as `file:line:col: message`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{file}:{line}:{col}: {message}")]
pub struct WorldError {
    pub file: String,
    pub line: usize,
    pub col: usize,
    pub message: String,
}

/// A validated world. `cells[y * width + x]` is 1 for a wall, 0 for free; row 0 is the first row of
/// the file, and y grows downwards.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct World {
    pub name: String,
    pub width: usize,
    pub height: usize,
    pub cells: Vec<u8>,
}

impl World {
    pub fn is_wall(&self, x: i32, y: i32) -> bool {
        x < 0
            || y < 0
            || x >= self.width as i32
            || y >= self.height as i32
            || self.cells[y as usize * self.width + x as usize] != 0
    }

    /// D of the fitness function: half the world's greatest dimension (docs/DESIGN.md, "Fitness and evolution").
    pub fn min_competence_distance(&self) -> f64 {
        self.width.max(self.height) as f64 / 2.0
    }

    pub fn free_cells(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        (0..self.height)
            .flat_map(move |y| (0..self.width).map(move |x| (x, y)))
            .filter(|&(x, y)| self.cells[y * self.width + x] == 0)
    }

    /// The world as text, in the file format (used in replays so that they render on their own).
    pub fn to_text(&self) -> String {
        let mut s = String::with_capacity((self.width + 1) * self.height);
        for y in 0..self.height {
            for x in 0..self.width {
                s.push(if self.cells[y * self.width + x] != 0 { '#' } else { '.' });
            }
            s.push('\n');
        }
        s
    }

    /// Read and validate a world file; the name is the file stem.
    pub fn load(path: &Path) -> Result<World, WorldError> {
        let file = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|e| WorldError {
            file: file.clone(),
            line: 0,
            col: 0,
            message: format!("cannot read: {e}"),
        })?;
        let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        World::parse(&bytes, &file, &name)
    }

    /// Parse and validate world text. `file` is used in error messages only.
    pub fn parse(bytes: &[u8], file: &str, name: &str) -> Result<World, WorldError> {
        let err = |line: usize, col: usize, message: String| WorldError { file: file.to_string(), line, col, message };
        let text = match std::str::from_utf8(bytes) {
            Ok(t) => t,
            Err(e) => {
                let upto = &bytes[..e.valid_up_to()];
                let line = upto.iter().filter(|&&b| b == b'\n').count() + 1;
                let line_start = upto.iter().rposition(|&b| b == b'\n').map_or(0, |p| p + 1);
                let col = String::from_utf8_lossy(&upto[line_start..]).chars().count() + 1;
                return Err(err(line, col, "not valid UTF-8".into()));
            }
        };
        // Rows: (line number, content) for non-comment lines; trailing empty lines are allowed.
        let mut rows: Vec<(usize, &str)> = Vec::new();
        for (i, raw) in text.split('\n').enumerate() {
            let line = raw.strip_suffix('\r').unwrap_or(raw);
            if line.starts_with(';') {
                continue;
            }
            rows.push((i + 1, line));
        }
        while rows.last().is_some_and(|(_, l)| l.is_empty()) {
            rows.pop();
        }
        if rows.is_empty() {
            return Err(err(1, 1, "empty world: no rows of cells".into()));
        }
        let width = rows[0].1.chars().count();
        let mut cells = Vec::with_capacity(width * rows.len());
        for &(ln, line) in &rows {
            let mut n = 0;
            for (ci, ch) in line.chars().enumerate() {
                match ch {
                    '#' => cells.push(1u8),
                    '.' => cells.push(0u8),
                    _ => {
                        return Err(err(
                            ln,
                            ci + 1,
                            format!("unknown character {ch:?} (expected '#' wall or '.' free)"),
                        ))
                    }
                }
                n += 1;
            }
            if n != width {
                return Err(err(ln, n.min(width) + 1, format!("ragged row: {n} cells, but the first row has {width}")));
            }
        }
        let height = rows.len();
        let first = rows[0].0;
        for (what, side) in [("width", width), ("height", height)] {
            if side < MIN_SIDE {
                return Err(err(first, 1, format!("world too small: {what} {side}, at least {MIN_SIDE} needed")));
            }
            if side > MAX_SIDE {
                return Err(err(first, 1, format!("world too large: {what} {side}, at most {MAX_SIDE} allowed")));
            }
        }
        let world = World { name: name.to_string(), width, height, cells };
        let free: Vec<(usize, usize)> = world.free_cells().collect();
        if free.is_empty() {
            return Err(err(first, 1, "no free space: every cell is a wall".into()));
        }
        // Connectivity (4-neighbour flood fill from the first free cell).
        let mut seen = vec![false; width * height];
        let mut stack = vec![free[0]];
        seen[free[0].1 * width + free[0].0] = true;
        let mut reached = 0;
        while let Some((x, y)) = stack.pop() {
            reached += 1;
            for (dx, dy) in [(1i32, 0i32), (-1, 0), (0, 1), (0, -1)] {
                let (nx, ny) = (x as i32 + dx, y as i32 + dy);
                if !world.is_wall(nx, ny) && !seen[ny as usize * width + nx as usize] {
                    seen[ny as usize * width + nx as usize] = true;
                    stack.push((nx as usize, ny as usize));
                }
            }
        }
        if reached != free.len() {
            let &(x, y) = free.iter().find(|&&(x, y)| !seen[y * width + x]).unwrap();
            return Err(err(
                rows[y].0,
                x + 1,
                format!("free cell cannot be reached from the free cell at row {}, column {}: all free cells must be connected", rows[free[0].1].0, free[0].0 + 1),
            ));
        }
        if free.len() < MIN_FREE_CELLS {
            return Err(err(
                first,
                1,
                format!("no room for goals and robots: {} free cells, at least {MIN_FREE_CELLS} needed", free.len()),
            ));
        }
        // Two goals must fit at least D apart (centres of free cells are a lower bound of what setup can find).
        let d = world.min_competence_distance();
        let d2 = d * d;
        let far_pair = free.iter().any(|&(ax, ay)| {
            free.iter().any(|&(bx, by)| ((ax as f64 - bx as f64).powi(2) + (ay as f64 - by as f64).powi(2)) >= d2)
        });
        if !far_pair {
            return Err(err(
                first,
                1,
                format!("no room for goals: no two free cells are {d} units apart (half the greatest dimension)"),
            ));
        }
        Ok(world)
    }
}

/// The built-in worlds, embedded so that every command runs with no files around it.
pub const EMBEDDED: &[(&str, &str)] = &[
    ("01-arena", include_str!("../worlds/01-arena.txt")),
    ("02-wall", include_str!("../worlds/02-wall.txt")),
    ("03-walls", include_str!("../worlds/03-walls.txt")),
    ("04-rooms", include_str!("../worlds/04-rooms.txt")),
    ("05-corridors", include_str!("../worlds/05-corridors.txt")),
    ("06-halls", include_str!("../worlds/06-halls.txt")),
    ("07-maze", include_str!("../worlds/07-maze.txt")),
    ("07-maze-b", include_str!("../worlds/07-maze-b.txt")),
    ("07-maze-c", include_str!("../worlds/07-maze-c.txt")),
    ("07-maze-d", include_str!("../worlds/07-maze-d.txt")),
    ("07-maze-e", include_str!("../worlds/07-maze-e.txt")),
    ("eval-maze", include_str!("../worlds/eval-maze.txt")),
];

fn embedded(name: &str) -> World {
    let (n, t) = EMBEDDED.iter().find(|(n, _)| *n == name).expect("an embedded world");
    World::parse(t.as_bytes(), &format!("worlds/{n}.txt"), n).expect("embedded world is valid")
}

/// Resolve a world argument: a path to a file, or the name (or number prefix, "07") of a built-in world.
pub fn resolve(arg: &str) -> anyhow::Result<World> {
    let p = PathBuf::from(arg);
    if p.exists() {
        return Ok(World::load(&p)?);
    }
    let exact: Vec<_> = EMBEDDED.iter().filter(|(n, _)| *n == arg).collect();
    let found: Vec<_> = if exact.is_empty() {
        // "07" or "maze": the first world of that number or name (07-maze, not its other layouts)
        EMBEDDED
            .iter()
            .filter(|(n, _)| n.split('-').next() == Some(arg) || n.split_once('-').map(|x| x.1) == Some(arg))
            .take(1)
            .collect()
    } else {
        exact
    };
    match found.as_slice() {
        [(name, text)] => Ok(World::parse(text.as_bytes(), &format!("worlds/{name}.txt"), name)?),
        _ => anyhow::bail!(
            "unknown world {arg:?}: not a file, nor a built-in world ({})",
            EMBEDDED.iter().map(|(n, _)| *n).collect::<Vec<_>>().join(", ")
        ),
    }
}

/// The seven training worlds in order, 01-arena … 07-maze.
pub fn training_worlds() -> Vec<World> {
    ["01-arena", "02-wall", "03-walls", "04-rooms", "05-corridors", "06-halls", "07-maze"]
        .iter()
        .map(|n| embedded(n))
        .collect()
}

/// The layouts of world 7 a run may train on (`evolve.maze_layouts`): 07-maze, then 07-maze-b … -e.
pub fn maze_layouts() -> Vec<World> {
    ["07-maze", "07-maze-b", "07-maze-c", "07-maze-d", "07-maze-e"].iter().map(|n| embedded(n)).collect()
}

/// The evaluation world of tournaments: a maze like world 7 that no run trains on.
pub fn evaluation_world() -> World {
    embedded("eval-maze")
}
