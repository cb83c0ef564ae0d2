//! Evaluation tournaments (docs/DESIGN.md, "Fitness and evolution"; the paper's §4.2): controllers against an opponent (by default the
//! knowledge-based controller) on one fixed, seeded set of starts in the evaluation world, colours
//! alternating, with 95% Wilson intervals on the win, loss and draw rates.

use crate::backend::Backend;
use crate::config::ValidConfig;
use crate::game::{Batch, Controller, GameSpec};
use crate::result::{TeamResult, GREEN, RED};
use crate::rng::derive;
use crate::world::World;
use anyhow::Result;
use serde::Serialize;

/// The Wilson score interval for `k` successes in `n` trials at `z` (1.96 for 95%), as rates.
pub fn wilson(k: u32, n: u32, z: f64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / (1.0 + z2 / n);
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

/// One controller's tournament record (wins and losses are the controller's).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Record {
    pub label: String,
    pub games: u32,
    pub wins: u32,
    pub losses: u32,
    pub draws: u32,
    /// 95% Wilson intervals of the rates.
    pub wins_ci: (f64, f64),
    pub losses_ci: (f64, f64),
    pub draws_ci: (f64, f64),
}

/// Game `i` of a tournament: start `i` of the seeded set, the controller red when `i` is even.
pub fn tournament_specs(controller: &Controller, opponent: &Controller, games: usize, seed: u64) -> Vec<GameSpec> {
    (0..games as u64)
        .map(|i| {
            let (red, green) = if i % 2 == 0 {
                (controller.clone(), opponent.clone())
            } else {
                (opponent.clone(), controller.clone())
            };
            GameSpec { world: 0, start_seed: derive(seed, i), red, green }
        })
        .collect()
}

/// Play every controller's tournament, all in one batch.
pub fn tournament(
    cfg: &ValidConfig,
    world: &World,
    controllers: &[(String, Controller)],
    opponent: &Controller,
    games: usize,
    seed: u64,
    backend: &dyn Backend,
) -> Result<Vec<Record>> {
    anyhow::ensure!(games > 0, "a tournament needs at least one game");
    let specs: Vec<GameSpec> =
        controllers.iter().flat_map(|(_, c)| tournament_specs(c, opponent, games, seed)).collect();
    let batch = Batch::new(cfg, std::slice::from_ref(world), &specs)?;
    let results = backend.play_outcomes(batch)?;
    Ok(controllers
        .iter()
        .enumerate()
        .map(|(ci, (label, _))| {
            let (mut w, mut l, mut d) = (0, 0, 0);
            for (i, r) in results[ci * games..(ci + 1) * games].iter().enumerate() {
                match r.team(if i % 2 == 0 { RED } else { GREEN }).result {
                    TeamResult::Draw => d += 1,
                    TeamResult::Win => w += 1,
                    TeamResult::Loss => l += 1,
                }
            }
            let n = games as u32;
            Record {
                label: label.clone(),
                games: n,
                wins: w,
                losses: l,
                draws: d,
                wins_ci: wilson(w, n, 1.96),
                losses_ci: wilson(l, n, 1.96),
                draws_ci: wilson(d, n, 1.96),
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_matches_known_values() {
        // 120 of 240 → [0.4373, 0.5627]; 0 of 10 → [0, 0.2775]; 10 of 10 → [0.7225, 1]
        let (lo, hi) = wilson(120, 240, 1.96);
        assert!((lo - 0.4373).abs() < 1e-3 && (hi - 0.5627).abs() < 1e-3, "{lo} {hi}");
        let (lo, hi) = wilson(0, 10, 1.96);
        assert!(lo == 0.0 && (hi - 0.2775).abs() < 1e-3);
        let (lo, hi) = wilson(10, 10, 1.96);
        assert!((lo - 0.7225).abs() < 1e-3 && (hi - 1.0).abs() < 1e-12);
    }

    #[test]
    fn colours_alternate_on_shared_starts() {
        let s = tournament_specs(&Controller::Kb, &Controller::Idle, 6, 9);
        assert!(matches!((&s[0].red, &s[0].green), (Controller::Kb, Controller::Idle)));
        assert!(matches!((&s[1].red, &s[1].green), (Controller::Idle, Controller::Kb)));
        let t = tournament_specs(&Controller::Idle, &Controller::Kb, 6, 9);
        assert_eq!(
            s.iter().map(|g| g.start_seed).collect::<Vec<_>>(),
            t.iter().map(|g| g.start_seed).collect::<Vec<_>>()
        );
    }
}
