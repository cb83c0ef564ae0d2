//! The oracle: a controller that knows the map, the ceiling a network is measured against. It never
//! takes part in training or selection; it is a name (`oracle`) wherever a controller is named.
//!
//! It knows its world and both goals: a shortest-path distance field to the cell of the goal it
//! attacks ([`distance_field`], computed when a batch is built, once for each world, goal cell and own
//! goal), and it drives the same two wheels at the same speed limits as every other controller, in
//! integer arithmetic, so every backend plays it alike (shaders/oracle.wgsl mirrors [`steer`]).
//!
//! Rules: in the goal's own cell it heads straight for the goal. Elsewhere it picks the neighbouring
//! cell (of eight; a diagonal one only where both cells beside the diagonal are free) that is nearest
//! the goal and nearer than its own, skipping a cell that another robot is near (within [`TAKEN`] of
//! its centre, or within [`IN_THE_WAY`] of the way there: robots that near are within its sensors'
//! reach) and a way that passes too near its own goal (a robot may not come within the two radii of
//! a goal, so its own goal stands in its way like a wall; the field routes around it alike). It then
//! follows the line from its cell's centre to the next one's: first back onto it where it is more
//! than [`ON_LINE`] off, then on to the next centre. Corridors are one unit wide and robots 0.7
//! across, so a robot that made straight for the next centre would catch the inner corner of every
//! bend. Where every nearer cell is taken, it waits. It turns on the spot while the target is more
//! than about 27° off its heading, and steers in proportion to the error below that. It does not
//! defend: it is the ceiling of attack, and the way it loses is a faster capture by the other side.

use crate::fixed::{tables, trig_index, VAL_ONE};
use crate::layout::{Game, Robot, StepParams, WorldHeader, CTRL_ORACLE};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

/// A field's value for a wall.
pub const WALL: u32 = u32::MAX;
/// A field's value for a free cell from which the goal cannot be reached.
pub const UNREACHED: u32 = u32::MAX - 1;
/// Costs of a step to an edge-adjacent and to a diagonal cell (5 : 7 is within 1 % of 1 : √2).
pub const STRAIGHT: u32 = 5;
pub const DIAGONAL: u32 = 7;
/// How far (Q10, 0.08 units: one step at the default wheel speed) a robot may be off the line it
/// follows before it steers back onto it first.
pub const ON_LINE: i32 = 82;
/// How near (Q10, 0.9 units) another robot may be to the centre of a cell before the oracle counts
/// the cell as taken: a robot 0.7 across in it, or reaching into it from beside.
pub const TAKEN: i32 = 922;
/// How near (Q10, 0.72 units: two radii and a little) another robot may be to the midpoint between
/// this cell's centre and the next's before it is in the way.
pub const IN_THE_WAY: i32 = 737;
/// What a robot keeps clear of its own goal beyond the two radii (Q10, 0.1 units: [`ON_LINE`] and a
/// little), so that a way between two cell centres that passes nearer is closed to it.
pub const GOAL_MARGIN: i32 = 102;

/// The eight neighbours in the order ties are broken: the edge-adjacent ones first.
pub const NEIGHBOURS: [(i32, i32); 8] = [(1, 0), (0, 1), (-1, 0), (0, -1), (1, 1), (-1, 1), (-1, -1), (1, -1)];

/// Does the way from the centre of the cell whose centre is `(gx, gy)` away from a point (Q10) to the
/// next cell's, `(dx, dy)` on, pass within `clear` (Q10, under 2^12) of that point? In units of the
/// way itself, so that every product stays below 2^26.
pub fn passes_near(gx: i32, gy: i32, dx: i32, dy: i32, clear: i32) -> bool {
    // |(gx, gy)| under 3 units where it matters; farther, the way (at most 1.5 units) cannot reach
    if gx.abs() > 3 << 10 || gy.abs() > 3 << 10 {
        return false;
    }
    let (d2, along, across) = (dx * dx + dy * dy, gx * dx + gy * dy, gx * dy - gy * dx);
    if along <= 0 {
        gx * gx + gy * gy < clear * clear
    } else if along >= d2 << 10 {
        let (ux, uy) = (gx - (dx << 10), gy - (dy << 10));
        ux * ux + uy * uy < clear * clear
    } else {
        across * across < clear * clear * d2
    }
}

/// Shortest-path distances (in [`STRAIGHT`] / [`DIAGONAL`] steps) from every cell of a packed world
/// (`w` over `cells`, with their wall border) to cell `goal`, laid out as the world's cells are (the
/// border included, so that a neighbour is never out of bounds): [`WALL`] for walls, [`UNREACHED`]
/// for cells that cannot reach the goal. A diagonal step needs both cells beside it free, and no step
/// may pass within `clear` (Q10) of `own` (the team's own goal, Q10; a robot may not come within the
/// two radii of a goal, so its own goal stands in its way), as in [`steer`].
pub fn distance_field(w: &WorldHeader, cells: &[u32], goal: (i32, i32), own: (i32, i32), clear: i32) -> Vec<u32> {
    let stride = w.stride as i32;
    let len = (w.height as usize + 2) * w.stride as usize;
    let base = w.cell_offset as usize;
    let wall = |j: i32| cells[base + j as usize] != 0;
    let mut dist: Vec<u32> = cells[base..base + len].iter().map(|&c| if c != 0 { WALL } else { UNREACHED }).collect();
    let start = (goal.1 + 1) * stride + goal.0 + 1;
    let mut heap = BinaryHeap::new();
    dist[start as usize] = 0;
    heap.push(Reverse((0u32, start)));
    // Dijkstra: each cell's distance is unique whatever order equal keys come out in
    while let Some(Reverse((d, j))) = heap.pop() {
        if d > dist[j as usize] {
            continue;
        }
        let (x, y) = (j % stride - 1, j / stride - 1);
        let (gx, gy) = (own.0 - (x << 10) - 512, own.1 - (y << 10) - 512);
        for (dx, dy) in NEIGHBOURS {
            let n = j + dy * stride + dx;
            let diagonal = dx != 0 && dy != 0;
            // border cells are walls, so a free cell's neighbours are all inside the array; the step
            // from n to j is closed where the step from j to n is (the same segment)
            if wall(n) || (diagonal && (wall(j + dx) || wall(j + dy * stride))) || passes_near(gx, gy, dx, dy, clear) {
                continue;
            }
            let nd = d + if diagonal { DIAGONAL } else { STRAIGHT };
            if nd < dist[n as usize] {
                dist[n as usize] = nd;
                heap.push(Reverse((nd, n)));
            }
        }
    }
    dist
}

/// The distance fields of a batch's oracle teams, one for each (world, goal cell, own goal), packed
/// one after another; a game's controller code names its field (`CTRL_ORACLE + field`).
#[derive(Debug, Clone, Default)]
pub struct Fields {
    /// Each field's first word in [`Fields::words`] and the row stride of its world.
    pub heads: Vec<[u32; 2]>,
    pub words: Vec<u32>,
    /// Each field's (world, goal cell x, y, own goal x, y (Q10)), and the field of each.
    keys: Vec<Key>,
    index: HashMap<Key, u32>,
}

type Key = (u32, i32, i32, i32, i32);

/// What a robot of `p`'s radii keeps clear of its own goal (Q10).
pub fn goal_clearance(p: &StepParams) -> i32 {
    p.robot_radius + p.goal_radius + GOAL_MARGIN
}

impl Fields {
    /// The field of world `world` (its header `w` over the packed `cells`) toward the goal at `goal`
    /// around the team's own goal at `own` (both Q16), for robots and goals of `p`'s radii; computed
    /// the first time it is asked for.
    pub fn field_for(
        &mut self,
        p: &StepParams,
        world: u32,
        w: &WorldHeader,
        cells: &[u32],
        goal: (i32, i32),
        own: (i32, i32),
    ) -> u32 {
        let cell = (goal.0 >> crate::fixed::POS_SHIFT, goal.1 >> crate::fixed::POS_SHIFT);
        let own = (own.0 >> 6, own.1 >> 6);
        let key = (world, cell.0, cell.1, own.0, own.1);
        if let Some(&f) = self.index.get(&key) {
            return f;
        }
        let f = self.heads.len() as u32;
        self.heads.push([self.words.len() as u32, w.stride]);
        self.words.extend(distance_field(w, cells, cell, own, goal_clearance(p)));
        self.keys.push(key);
        self.index.insert(key, f);
        f
    }

    /// Field `f`'s words and its world's row stride.
    pub fn field(&self, f: u32) -> (&[u32], u32) {
        let [at, stride] = self.heads[f as usize];
        let end = self.heads.get(f as usize + 1).map_or(self.words.len(), |h| h[0] as usize);
        (&self.words[at as usize..end], stride)
    }

    /// Field `f` of `other` added to these fields (for a sub-batch), its index here returned.
    pub fn push_from(&mut self, other: &Fields, f: u32) -> u32 {
        let key = other.keys[f as usize];
        if let Some(&n) = self.index.get(&key) {
            return n;
        }
        let (words, stride) = other.field(f);
        let n = self.heads.len() as u32;
        self.heads.push([self.words.len() as u32, stride]);
        self.words.extend_from_slice(words);
        self.keys.push(key);
        self.index.insert(key, n);
        n
    }

    /// The fields `games` follow, and nothing else, their controller codes renumbered to them (a
    /// sub-batch's fields; a batch's after many restarts).
    pub fn for_games(&self, games: &mut [Game]) -> Fields {
        let mut kept = Fields::default();
        for c in games.iter_mut().flat_map(|g| g.controller.iter_mut()) {
            if *c >= CTRL_ORACLE {
                *c = CTRL_ORACLE + kept.push_from(self, *c - CTRL_ORACLE);
            }
        }
        kept
    }

    pub fn len(&self) -> usize {
        self.heads.len()
    }

    pub fn is_empty(&self) -> bool {
        self.heads.is_empty()
    }
}

/// Words of a field for world `w` (its cells with the border): what an oracle team may add to a game.
pub fn field_words(width: usize, height: usize) -> usize {
    (width + 2) * (height + 2)
}

/// Wheel commands (left, right), Q12, of robot `i` of `game`, an oracle following `field` (its words
/// and row stride) toward the goal of the other team, in a game of `p`.
// kept out of line: inlined into the step's `think`, it slowed the network games' step by 4.5 %
// (docs/bench-pinned.sh)
#[inline(never)]
pub fn steer(p: &StepParams, field: (&[u32], u32), game: &Game, robots: &[Robot], i: usize) -> (i32, i32) {
    let (team_size, clear) = (p.team_size as usize, goal_clearance(p));
    let (field, stride) = (field.0, field.1 as i32);
    let r = &robots[i];
    let team = i / team_size;
    let opp = 1 - team;
    let (cx, cy) = (r.x >> 16, r.y >> 16);
    let here = (cy + 1) * stride + cx + 1;
    let at = |j: i32| field[j as usize];
    // the robot's offset from its cell's centre, Q10 (within ±512)
    let (ex, ey) = ((r.x >> 6) - (cx << 10) - 512, (r.y >> 6) - (cy << 10) - 512);
    let (vx, vy) = if at(here) == 0 {
        ((game.goal_x[opp] >> 6) - (r.x >> 6), (game.goal_y[opp] >> 6) - (r.y >> 6))
    } else {
        // each other robot's offset from this cell's centre, Q10 (within a cell or two of it where it
        // matters; farther ones are left out, so that the squares below stay small)
        let (ox, oy) = ((cx << 10) + 512, (cy << 10) + 512);
        let (gx, gy) = ((game.goal_x[team] >> 6) - ox, (game.goal_y[team] >> 6) - oy);
        let (mut best, mut bd) = (None, at(here));
        for (dx, dy) in NEIGHBOURS {
            let d = at(here + dy * stride + dx);
            let cut = (dx != 0 && dy != 0 && (at(here + dx) == WALL || at(here + dy * stride) == WALL))
                || passes_near(gx, gy, dx, dy, clear);
            // taken: another robot near the cell's centre or in the way to it
            let (nx, ny, mx, my) = (ox + (dx << 10), oy + (dy << 10), ox + (dx << 9), oy + (dy << 9));
            if d < bd && !cut && !taken(robots, i, nx, ny, TAKEN) && !taken(robots, i, mx, my, IN_THE_WAY) {
                (best, bd) = (Some((dx, dy)), d);
            }
        }
        let Some((dx, dy)) = best else {
            return (0, 0);
        };
        // off the line through the centre along (dx, dy): `off` and `along` are |d| times the offset
        // across and along it; |d|² is 1 or 2
        let (off, along, d2) = (dx * ey - dy * ex, (dx * ex + dy * ey).max(0), dx * dx + dy * dy);
        if off * off > ON_LINE * ON_LINE * d2 {
            // to the nearest point of the way from the centre on (truncated toward zero, as WGSL
            // divides); behind the centre, to the centre: the line beyond the cell's centre may run
            // into a wall
            (along * dx / d2 - ex, along * dy / d2 - ey)
        } else {
            ((dx << 10) - ex, (dy << 10) - ey)
        }
    };
    toward(r.heading, vx, vy)
}

/// Does a robot other than `i` stand within `r` (Q10, at most 2^12) of the point (`x`, `y`) (Q10)?
fn taken(robots: &[Robot], i: usize, x: i32, y: i32, r: i32) -> bool {
    robots.iter().enumerate().any(|(j, o)| {
        let (dx, dy) = ((o.x >> 6) - x, (o.y >> 6) - y);
        j != i && dx.abs() < r && dy.abs() < r && dx * dx + dy * dy < r * r
    })
}

/// Wheel commands that turn a robot at `heading` toward the vector (`vx`, `vy`) (Q10, under 2^12
/// each, so the products below stay under 2^27): on the spot while the target is off by more than
/// atan(1/2) ≈ 27° (or behind), else forward, the turn in proportion to the tangent of the error (Q12).
pub fn toward(heading: i32, vx: i32, vy: i32) -> (i32, i32) {
    let t = tables();
    let k = trig_index(heading);
    let (c, s) = (t.cos[k], t.sin[k]);
    let dot = c * vx + s * vy;
    let cross = c * vy - s * vx;
    if dot <= 0 || 2 * cross.abs() > dot {
        // a positive cross product needs the heading to grow: the right wheel forward
        return if cross >= 0 { (-VAL_ONE, VAL_ONE) } else { (VAL_ONE, -VAL_ONE) };
    }
    let turn = (cross / (dot >> 12).max(1)).clamp(-VAL_ONE / 2, VAL_ONE / 2);
    let base = VAL_ONE - turn.abs();
    (base - turn, base + turn)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::pack_world;
    use crate::world::World;

    fn packed(text: &[u8]) -> (WorldHeader, Vec<u32>) {
        let w = World::parse(text, "test", "test").unwrap();
        let mut cells = Vec::new();
        (pack_world(&w, &mut cells), cells)
    }

    #[test]
    fn the_field_counts_steps_around_walls_and_never_cuts_a_corner() {
        // a U: from the left arm's top down, along the bottom and up the right arm
        let (h, cells) = packed(b"#.###.#\n#.###.#\n#.###.#\n#.###.#\n#.....#\n#.....#\n");
        let f = distance_field(&h, &cells, (1, 0), (-99 << 10, 0), 0);
        let at = |x: i32, y: i32| f[((y + 1) * h.stride as i32 + x + 1) as usize];
        assert_eq!(at(1, 0), 0);
        assert_eq!(at(1, 3), 3 * STRAIGHT);
        // (2, 4) is diagonal to (1, 3), but (2, 3) is a wall: no corner cut
        assert_eq!(at(2, 4), 5 * STRAIGHT);
        assert_eq!(at(5, 0), 12 * STRAIGHT);
        assert_eq!(at(0, 0), WALL);
        assert_eq!(at(-1, -1), WALL);
    }

    #[test]
    fn open_floor_is_crossed_diagonally() {
        let (h, cells) = packed(b"......\n......\n......\n......\n......\n......\n");
        let f = distance_field(&h, &cells, (0, 0), (-99 << 10, 0), 0);
        // (3, 2): two diagonal steps and one straight
        assert_eq!(f[(3 * h.stride + 4) as usize], 2 * DIAGONAL + STRAIGHT);
    }

    #[test]
    fn the_turn_is_toward_the_target_and_on_the_spot_when_it_is_far_off() {
        // heading 0 is +x; a target ahead and a little to +y turns toward +y (the right wheel faster)
        let (l, r) = toward(0, 1000, 100);
        assert!(r > l && l > 0, "{l} {r}");
        assert_eq!(toward(0, 1000, 0), (VAL_ONE, VAL_ONE));
        assert_eq!(toward(0, 100, 1000), (-VAL_ONE, VAL_ONE));
        assert_eq!(toward(0, 100, -1000), (VAL_ONE, -VAL_ONE));
        assert_eq!(toward(0, -1000, 0), (-VAL_ONE, VAL_ONE));
    }
}
