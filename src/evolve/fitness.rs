//! The bimodal fitness of the paper (§3, equations 1–3 and Table 1).
//!
//! Mode 1, the bootstrap mode, rewards getting away from the start: per game
//! `F_dist − s·[stuck] − m·[saturated]` with `F_dist = −α(D − d)` when `d < D`, else 0, summed over the
//! individual's two games (≤ 0). Mode 2, the competitive mode, counts wins: win-win 3, win-draw 1,
//! win-lose 0.5. Information from mode 2 supersedes mode 1 entirely: an individual that won a game gets
//! its mode 2 score, whatever its mode 1 would have been.

use crate::config::{CoevolutionConfig, FitnessConfig};
use crate::result::TeamRecord;

/// What one game said about one individual (the team it played).
pub type GameRecord = TeamRecord;

/// One reciprocal pair of an individual in coevolution: its opponent (a population index, or
/// `population + j` for the j-th hall-of-fame opponent of the generation) and its two games.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairRecord {
    pub opponent: usize,
    pub games: [GameRecord; 2],
}

/// Table 1's points of a pair, plus `capture_bonus · (1 − step / max_steps)` for each game won.
pub fn pair_points(p: &PairRecord, f: &FitnessConfig, c: &CoevolutionConfig, max_steps: u32) -> f64 {
    let table = mode2_pair(&p.games[0], &p.games[1], f).unwrap_or(0.0);
    let early: f64 = p
        .games
        .iter()
        .filter(|g| g.won())
        .map(|g| c.capture_bonus * (1.0 - g.capture_step as f64 / max_steps as f64))
        .sum();
    table + early
}

/// The coevolution fitness of every individual from its pairs (all individuals play the same number).
///
/// As in the paper, an individual that won a game gets mode 2 only, one that won none the sum of mode 1
/// over its games (≤ 0). Mode 2 is the sum of [`pair_points`] over its pairs; with `sharing`, each
/// opponent's points are divided by the number of individuals that scored against that opponent
/// (Rosin & Belew's competitive fitness sharing), so beating an opponent that few beat is worth more.
/// Mode 1 uses `c.saturation_penalty` as m.
pub fn coevolution_fitness(
    pairs: &[Vec<PairRecord>],
    d_min: f64,
    f: &FitnessConfig,
    c: &CoevolutionConfig,
    max_steps: u32,
) -> Vec<f64> {
    let mode1 = FitnessConfig { saturation_penalty: c.saturation_penalty, ..f.clone() };
    let points: Vec<Vec<f64>> =
        pairs.iter().map(|ps| ps.iter().map(|p| pair_points(p, f, c, max_steps)).collect()).collect();
    let opponents = pairs.iter().flatten().map(|p| p.opponent + 1).max().unwrap_or(0);
    let mut beaters = vec![0u32; opponents];
    for (ps, pts) in pairs.iter().zip(&points) {
        for (p, &x) in ps.iter().zip(pts) {
            if x > 0.0 {
                beaters[p.opponent] += 1;
            }
        }
    }
    pairs
        .iter()
        .zip(&points)
        .map(|(ps, pts)| {
            let approach: f64 = ps.iter().flat_map(|p| &p.games).map(|g| approach_points(g, d_min, c)).sum();
            approach
                + if ps.iter().any(|p| p.games.iter().any(|g| g.won())) {
                    ps.iter()
                        .zip(pts)
                        .map(|(p, &x)| if c.sharing && x > 0.0 { x / beaters[p.opponent] as f64 } else { x })
                        .sum::<f64>()
                } else {
                    ps.iter().flat_map(|p| &p.games).map(|g| mode1_game(g, d_min, &mode1)).sum::<f64>()
                }
        })
        .collect()
}

/// The approach credit of one game (`coevolution.approach_bonus`): for a game the individual did not
/// win, `approach_bonus · max(0, 1 − approach / D)`; 0 for a won game, which Table 1 already pays.
pub fn approach_points(g: &GameRecord, d_min: f64, c: &CoevolutionConfig) -> f64 {
    if g.won() || c.approach_bonus == 0.0 {
        return 0.0;
    }
    c.approach_bonus * (1.0 - g.approach / d_min).max(0.0)
}

/// Mode 1 of one game: `F_dist − s·stuck − m·saturated`, with D the world's minimal competence distance.
pub fn mode1_game(g: &GameRecord, d_min: f64, f: &FitnessConfig) -> f64 {
    let alpha = f.alpha_d / d_min;
    let dist = if g.distance < d_min { -alpha * (d_min - g.distance) } else { 0.0 };
    dist - if g.stuck { f.stuck_penalty } else { 0.0 } - if g.saturated { f.saturation_penalty } else { 0.0 }
}

/// Mode 2 of a reciprocal pair (Table 1), or None if the individual won neither game.
pub fn mode2_pair(a: &GameRecord, b: &GameRecord, f: &FitnessConfig) -> Option<f64> {
    let wins = a.won() as u32 + b.won() as u32;
    match wins {
        0 => None,
        2 => Some(f.win_win),
        _ => {
            let other = if a.won() { b } else { a };
            Some(if other.lost() { f.win_lose } else { f.win_draw })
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
    if games.iter().any(|g| g.won()) {
        games.chunks(2).map(|p| mode2_pair(&p[0], &p[1], f).unwrap_or(0.0)).sum()
    } else {
        games.iter().map(|g| mode1_game(g, d_min, f)).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::result::TeamResult;

    fn rec(result: &str, distance: f64, stuck: bool, saturated: bool) -> GameRecord {
        let result = match result {
            "win" => TeamResult::Win,
            "loss" => TeamResult::Loss,
            _ => TeamResult::Draw,
        };
        let capture_step = if result == TeamResult::Win { 100 } else { 0 };
        GameRecord { result, distance, stuck, saturated, capture_step, approach: 6.0 }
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
        assert!(
            mode1_game(&rec("draw", 5.0, false, false), D, &f) > mode1_game(&rec("draw", 4.0, false, false), D, &f)
        );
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

    fn pair(opponent: usize, a: GameRecord, b: GameRecord) -> PairRecord {
        PairRecord { opponent, games: [a, b] }
    }

    #[test]
    fn coevolution_fitness_without_sharing_sums_table_1_or_mode_1() {
        let f = FitnessConfig::default();
        let c = CoevolutionConfig { sharing: false, capture_bonus: 0.0, saturation_penalty: 0.5, ..Default::default() };
        let (w, l, d) = (rec("win", 1.0, true, true), rec("loss", 1.0, false, false), rec("draw", 6.0, false, false));
        let pairs = vec![
            vec![pair(1, w, w), pair(2, w, l)],
            vec![pair(0, l, l), pair(2, d, d)],
            vec![pair(0, l, w), pair(1, d, d)],
        ];
        let fit = coevolution_fitness(&pairs, D, &f, &c, 1000);
        assert_eq!(fit[0], 3.5);
        assert_eq!(fit[1], [l, l, d, d].iter().map(|g| mode1_game(g, D, &f)).sum::<f64>());
        assert_eq!(fit[2], 0.5);
        // coevolution's own m: a saturated non-winner loses less with m = 0
        let sat = rec("draw", 12.0, false, true);
        let m0 = CoevolutionConfig { saturation_penalty: 0.0, ..c.clone() };
        assert_eq!(coevolution_fitness(&[vec![pair(1, sat, sat)]], D, &f, &c, 1000), vec![-1.0]);
        assert_eq!(coevolution_fitness(&[vec![pair(1, sat, sat)]], D, &f, &m0, 1000), vec![0.0]);
    }

    #[test]
    fn sharing_divides_an_opponents_points_among_those_that_beat_it() {
        let f = FitnessConfig::default();
        let c = CoevolutionConfig { sharing: true, capture_bonus: 0.0, ..Default::default() };
        let (w, l) = (rec("win", 1.0, false, false), rec("loss", 1.0, false, false));
        // opponents 3 and 4 (hall members): three individuals win-win against 3, only individual 0 against 4
        let pairs = vec![
            vec![pair(3, w, w), pair(4, w, w)],
            vec![pair(3, w, w), pair(4, l, l)],
            vec![pair(3, w, w), pair(4, l, l)],
        ];
        let fit = coevolution_fitness(&pairs, D, &f, &c, 1000);
        assert_eq!(fit, vec![1.0 + 3.0, 1.0, 1.0], "the rare win over opponent 4 is worth three times the common one");
        // without sharing the two wins are worth the same
        let plain = coevolution_fitness(&pairs, D, &f, &CoevolutionConfig { sharing: false, ..c.clone() }, 1000);
        assert_eq!(plain, vec![6.0, 3.0, 3.0]);
        // a winner still ranks above every non-winner
        assert!(fit.iter().all(|&x| x > 0.0));
    }

    #[test]
    fn capture_bonus_rewards_early_captures_only() {
        let f = FitnessConfig::default();
        let c = CoevolutionConfig { sharing: false, capture_bonus: 1.0, ..Default::default() };
        let mut early = rec("win", 1.0, false, false);
        early.capture_step = 100;
        let mut late = early;
        late.capture_step = 900;
        let l = rec("loss", 1.0, false, false);
        let fit = coevolution_fitness(&[vec![pair(1, early, l)], vec![pair(0, late, l)]], D, &f, &c, 1000);
        assert!((fit[0] - (0.5 + 0.9)).abs() < 1e-12 && (fit[1] - (0.5 + 0.1)).abs() < 1e-12, "{fit:?}");
        // bonus 0 is Table 1
        let c0 = CoevolutionConfig { capture_bonus: 0.0, ..c };
        assert_eq!(coevolution_fitness(&[vec![pair(1, early, l)]], D, &f, &c0, 1000), vec![0.5]);
    }

    #[test]
    fn approach_bonus_credits_coming_near_the_goal_in_games_not_won() {
        let f = FitnessConfig::default();
        let c = CoevolutionConfig { sharing: true, capture_bonus: 0.0, approach_bonus: 1.0, ..Default::default() };
        let near = |result: &str, approach: f64| GameRecord { approach, ..rec(result, 12.0, false, false) };
        // no win: mode 1 (0 here) plus 1 − approach / D for each game
        let fit = coevolution_fitness(&[vec![pair(1, near("draw", 3.0), near("loss", 9.0))]], D, &f, &c, 1000);
        assert!((fit[0] - (0.75 + 0.25)).abs() < 1e-12, "{fit:?}");
        // farther than D earns nothing, and a won game earns its Table 1 points only
        let fit = coevolution_fitness(&[vec![pair(1, near("win", 0.5), near("draw", 20.0))]], D, &f, &c, 1000);
        assert_eq!(fit, vec![1.0]);
        // a winner with sharing keeps its approach credit unshared: two individuals beat opponent 2
        let pairs = vec![
            vec![pair(2, near("win", 0.5), near("draw", 6.0))],
            vec![pair(2, near("win", 0.5), near("draw", 12.0))],
        ];
        assert_eq!(coevolution_fitness(&pairs, D, &f, &c, 1000), vec![0.5 + 0.5, 0.5]);
        // coming nearer ranks higher among non-winners; bonus 0 is the paper's fitness
        let a = coevolution_fitness(&[vec![pair(1, near("draw", 2.0), near("draw", 2.0))]], D, &f, &c, 1000);
        let b = coevolution_fitness(&[vec![pair(1, near("draw", 8.0), near("draw", 8.0))]], D, &f, &c, 1000);
        assert!(a[0] > b[0]);
        let c0 = CoevolutionConfig { approach_bonus: 0.0, ..c };
        assert_eq!(
            coevolution_fitness(&[vec![pair(1, near("draw", 2.0), near("draw", 2.0))]], D, &f, &c0, 1000),
            vec![0.0]
        );
    }
}
