//! The knowledge-based controller (docs/DESIGN.md, "Networks"), the hand-coded benchmark opponent. It sees the same 150
//! readings as a network and computes its motor commands in integer arithmetic, so it runs unchanged on
//! every backend.
//!
//! Rules, in order: if the opponent goal is seen, steer toward the sector where it looks nearest and drive
//! on (slower when it is far to the side); else if an obstacle (wall or robot) is close ahead, turn on the
//! spot toward the more open side; else drive toward the most open sector.

use crate::fixed::VAL_ONE;
use crate::sense::{OPPONENT, OPPONENT_GOAL, SECTORS, TEAMMATE, WALL};

/// Proximity (Q12) ahead above which the controller turns on the spot: 11/12 is 1 unit at range 12.
pub const KB_BLOCKED: i32 = VAL_ONE * 11 / 12;
/// The central sectors that count as "ahead": 14 of the 30 six-degree sectors, ±42° of the heading.
pub const AHEAD: std::ops::Range<usize> = 8..22;

/// Sector offset from the heading, in units of half a sector: -29 (far negative side) ..= 29.
#[inline]
fn side(s: usize) -> i32 {
    2 * s as i32 - (SECTORS as i32 - 1)
}

/// Motor commands (left, right), Q12 in [-4096, 4096], from one robot's readings.
pub fn kb(readings: &[i32]) -> (i32, i32) {
    let half = SECTORS as i32 - 1;
    let goal = &readings[OPPONENT_GOAL * SECTORS..(OPPONENT_GOAL + 1) * SECTORS];
    let (mut gs, mut gv) = (0usize, 0i32);
    for (s, &v) in goal.iter().enumerate() {
        if v > gv {
            gv = v;
            gs = s;
        }
    }
    if gv > 0 {
        // turn in Q12: a positive side needs the right wheel faster (the heading grows)
        let turn = side(gs) * VAL_ONE / half;
        let base = VAL_ONE - turn.abs() / 2;
        return ((base - turn / 2).clamp(-VAL_ONE, VAL_ONE), (base + turn / 2).clamp(-VAL_ONE, VAL_ONE));
    }
    let mut obstacle = [0i32; SECTORS];
    for (s, o) in obstacle.iter_mut().enumerate() {
        *o = readings[WALL * SECTORS + s].max(readings[TEAMMATE * SECTORS + s]).max(readings[OPPONENT * SECTORS + s]);
    }
    let ahead = obstacle[AHEAD].iter().copied().max().unwrap_or(0);
    let neg: i32 = obstacle[..SECTORS / 2].iter().sum();
    let pos: i32 = obstacle[SECTORS / 2..].iter().sum();
    if ahead > KB_BLOCKED {
        // spin toward the side with less in the way (ties: positive side)
        return if neg < pos { (VAL_ONE, -VAL_ONE) } else { (-VAL_ONE, VAL_ONE) };
    }
    // most open sector; ties go to the one nearest the heading
    let mut open = SECTORS / 2;
    for s in 0..SECTORS {
        let better =
            obstacle[s] < obstacle[open] || (obstacle[s] == obstacle[open] && side(s).abs() < side(open).abs());
        if better {
            open = s;
        }
    }
    let turn = side(open) * VAL_ONE / (2 * half);
    let base = VAL_ONE - turn.abs();
    ((base - turn).clamp(-VAL_ONE, VAL_ONE), (base + turn).clamp(-VAL_ONE, VAL_ONE))
}
