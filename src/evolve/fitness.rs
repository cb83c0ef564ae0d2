//! The bimodal fitness of the paper (§3, equations 1–3 and Table 1).
//!
//! Mode 1, the bootstrap mode, rewards getting away from the start: per game
//! `F_dist − s·[stuck] − m·[saturated]` with `F_dist = −α(D − d)` when `d < D`, else 0, summed over the
//! individual's two games (≤ 0). Mode 2, the competitive mode, counts wins: win-win 3, win-draw 1,
//! win-lose 0.5. Information from mode 2 supersedes mode 1 entirely: an individual that won a game gets
//! its mode 2 score, whatever its mode 1 would have been.

use crate::config::FitnessConfig;
use crate::game::TeamStats;

/// What one game said about one individual (the team it played).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GameRecord {
    pub won: bool,
    pub lost: bool,
    /// Best robot's largest distance from its start, in units.
    pub distance: f64,
    pub stuck: bool,
    pub saturated: bool,
}

impl From<&TeamStats> for GameRecord {
    fn from(t: &TeamStats) -> Self {
        GameRecord { won: t.result == "win", lost: t.result == "loss", distance: t.best_distance, stuck: t.stuck, saturated: t.saturated }
    }
}

/// Mode 1 of one game: `F_dist − s·stuck − m·saturated`, with D the world's minimal competence distance.
pub fn mode1_game(g: &GameRecord, d_min: f64, f: &FitnessConfig) -> f64 {
    let alpha = f.alpha_d / d_min;
    let dist = if g.distance < d_min { -alpha * (d_min - g.distance) } else { 0.0 };
    dist - if g.stuck { f.stuck_penalty } else { 0.0 } - if g.saturated { f.saturation_penalty } else { 0.0 }
}

/// Mode 2 of a reciprocal pair (Table 1), or None if the individual won neither game.
pub fn mode2_pair(a: &GameRecord, b: &GameRecord, f: &FitnessConfig) -> Option<f64> {
    let wins = a.won as u32 + b.won as u32;
    match wins {
        0 => None,
        2 => Some(f.win_win),
        _ => {
            let other = if a.won { b } else { a };
            Some(if other.lost { f.win_lose } else { f.win_draw })
        }
    }
}

/// F of an individual from its two games: mode 2 if it won one, else the sum of mode 1 over both.
pub fn fitness(a: &GameRecord, b: &GameRecord, d_min: f64, f: &FitnessConfig) -> f64 {
    mode2_pair(a, b, f).unwrap_or_else(|| mode1_game(a, d_min, f) + mode1_game(b, d_min, f))
}

/// F over several reciprocal pairs (`evolve.pairs_per_generation`; the paper plays one): if the
/// individual won any game, the sum of Table 1's points over its pairs; otherwise the sum of mode 1
/// over all its games. `games` holds the pairs' games in order (2k records).
pub fn fitness_pairs(games: &[GameRecord], d_min: f64, f: &FitnessConfig) -> f64 {
    if games.iter().any(|g| g.won) {
        games.chunks(2).map(|p| mode2_pair(&p[0], &p[1], f).unwrap_or(0.0)).sum()
    } else {
        games.iter().map(|g| mode1_game(g, d_min, f)).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(result: &str, distance: f64, stuck: bool, saturated: bool) -> GameRecord {
        GameRecord { won: result == "win", lost: result == "loss", distance, stuck, saturated }
    }

    const D: f64 = 12.0;

    #[test]
    fn table_1_every_row() {
        let f = FitnessConfig::default();
        let w = rec("win", 3.0, true, true);
        let l = rec("loss", 0.0, true, true);
        let d = rec("draw", 0.0, true, true);
        assert_eq!(fitness(&w, &w, D, &f), 3.0, "win-win");
        assert_eq!(fitness(&w, &d, D, &f), 1.0, "win-draw");
        assert_eq!(fitness(&d, &w, D, &f), 1.0, "draw-win");
        assert_eq!(fitness(&w, &l, D, &f), 0.5, "win-lose");
        assert_eq!(fitness(&l, &w, D, &f), 0.5, "lose-win");
        // no win: mode 1 dominates (≤ 0)
        assert!(fitness(&d, &l, D, &f) <= 0.0);
        assert!(fitness(&d, &d, D, &f) <= 0.0);
        assert!(fitness(&l, &l, D, &f) <= 0.0);
    }

    #[test]
    fn mode_1_formula() {
        let f = FitnessConfig::default();
        // d < D: −α(D − d) with α = 1/D
        let g = rec("draw", 3.0, false, false);
        assert!((mode1_game(&g, D, &f) - (-(12.0 - 3.0) / 12.0)).abs() < 1e-12);
        // d ≥ D: 0
        assert_eq!(mode1_game(&rec("draw", 12.0, false, false), D, &f), 0.0);
        assert_eq!(mode1_game(&rec("loss", 20.0, false, false), D, &f), 0.0);
        // penalties s and m
        assert_eq!(mode1_game(&rec("draw", 12.0, true, false), D, &f), -0.5);
        assert_eq!(mode1_game(&rec("draw", 12.0, false, true), D, &f), -0.5);
        assert_eq!(mode1_game(&rec("draw", 12.0, true, true), D, &f), -1.0);
        // never moving, stuck and saturated: −1 − 0.5 − 0.5 per game
        assert_eq!(mode1_game(&rec("draw", 0.0, true, true), D, &f), -2.0);
        // the individual's mode 1 is the sum over its two games
        let a = rec("draw", 6.0, true, false);
        let b = rec("loss", 9.0, false, true);
        assert!((fitness(&a, &b, D, &f) - (-0.5 - 0.5 - 0.25 - 0.5)).abs() < 1e-12);
        // moving farther is better
        assert!(mode1_game(&rec("draw", 5.0, false, false), D, &f) > mode1_game(&rec("draw", 4.0, false, false), D, &f));
    }

    #[test]
    fn several_pairs_sum_table_1_or_mode_1() {
        let f = FitnessConfig::default();
        let w = rec("win", 1.0, true, true);
        let l = rec("loss", 1.0, false, false);
        let d = rec("draw", 6.0, false, false);
        // one pair: the same as `fitness`
        assert_eq!(fitness_pairs(&[w, d], D, &f), fitness(&w, &d, D, &f));
        assert_eq!(fitness_pairs(&[d, l], D, &f), fitness(&d, &l, D, &f));
        // win-win + win-lose + no win = 3 + 0.5 + 0
        assert_eq!(fitness_pairs(&[w, w, l, w, d, d], D, &f), 3.5);
        // no win anywhere: mode 1 over all six games
        let m1: f64 = [d, l, d, d, l, l].iter().map(|g| mode1_game(g, D, &f)).sum();
        assert_eq!(fitness_pairs(&[d, l, d, d, l, l], D, &f), m1);
    }

    #[test]
    fn mode_2_supersedes_mode_1() {
        let f = FitnessConfig::default();
        // a winner that was stuck, saturated and barely moved in the other game still scores mode 2 only
        let w = rec("win", 0.5, true, true);
        let l = rec("loss", 0.0, true, true);
        assert_eq!(fitness(&w, &l, D, &f), 0.5);
        // and any winner ranks above every non-winner, however far the non-winner travelled
        let far = rec("draw", 100.0, false, false);
        assert!(fitness(&w, &l, D, &f) > fitness(&far, &far, D, &f));
    }
}
