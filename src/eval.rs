//! Evaluation tournaments (docs/DESIGN.md, "Fitness and evolution"; the paper's §4.2): controllers against an opponent (by default the
//! knowledge-based controller) on one fixed, seeded set of starts in the evaluation world, colours
//! alternating, with 95% Wilson intervals on the win, loss and draw rates.

use crate::backend::Backend;
use crate::config::ValidConfig;
use crate::game::{Batch, Controller, GameSpec};
use crate::memory;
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
pub fn tournament_spec(controller: &Controller, opponent: &Controller, seed: u64, i: u64) -> GameSpec {
    let (red, green) = if i.is_multiple_of(2) {
        (controller.clone(), opponent.clone())
    } else {
        (opponent.clone(), controller.clone())
    };
    GameSpec { world: 0, start_seed: derive(seed, i), red, green }
}

/// Games `0..games` of a controller's tournament ([`tournament_spec`]).
pub fn tournament_specs(controller: &Controller, opponent: &Controller, games: usize, seed: u64) -> Vec<GameSpec> {
    (0..games as u64).map(|i| tournament_spec(controller, opponent, seed, i)).collect()
}

/// Game number `j` of every controller's tournament, one controller after another: controller
/// `j / games`'s game `j % games`.
pub fn entrant_game(
    controllers: &[(String, Controller)],
    opponent: &Controller,
    games: u64,
    seed: u64,
    j: u64,
) -> GameSpec {
    tournament_spec(&controllers[(j / games) as usize].1, opponent, seed, j % games)
}

/// Play every controller's tournament, in batches of at most [`memory::chunk_games`] games.
pub fn tournament(
    cfg: &ValidConfig,
    world: &World,
    controllers: &[(String, Controller)],
    opponent: &Controller,
    games: usize,
    seed: u64,
    backend: &dyn Backend,
) -> Result<Vec<Record>> {
    let k = cfg.game.team_size;
    let state =
        controllers.iter().map(|c| c.1.memory_state(k, world)).max().unwrap_or(0) + opponent.memory_state(k, world);
    let chunk = memory::chunk_games(k, state);
    tournament_in_chunks(cfg, world, controllers, opponent, games as u64, seed, backend, chunk, &|_| {})
}

/// Play every controller's tournament in batches of at most `chunk` games (game numbers as
/// [`entrant_game`]), calling `done(games played)` after each. Each game's result does not depend on
/// its batch, so the records do not depend on `chunk`; the memory taken is one batch's.
#[allow(clippy::too_many_arguments)]
pub fn tournament_in_chunks(
    cfg: &ValidConfig,
    world: &World,
    controllers: &[(String, Controller)],
    opponent: &Controller,
    games: u64,
    seed: u64,
    backend: &dyn Backend,
    chunk: u64,
    done: &dyn Fn(u64),
) -> Result<Vec<Record>> {
    anyhow::ensure!(games > 0, "a tournament needs at least one game");
    // the records count in u32: a Wilson interval has long stopped narrowing there
    anyhow::ensure!(games <= u32::MAX as u64, "a tournament of {games} games: at most {} per controller", u32::MAX);
    let total = games * controllers.len() as u64;
    let chunk = chunk.max(1);
    // [wins, losses, draws] of each controller
    let mut counts = vec![[0u32; 3]; controllers.len()];
    let mut start = 0;
    while start < total {
        let end = (start + chunk).min(total);
        let specs: Vec<GameSpec> = (start..end).map(|j| entrant_game(controllers, opponent, games, seed, j)).collect();
        let batch = Batch::new(cfg, std::slice::from_ref(world), &specs)?;
        for (j, r) in (start..end).zip(backend.play_outcomes(batch)?) {
            let side = if (j % games).is_multiple_of(2) { RED } else { GREEN };
            let k = match r.team(side).result {
                TeamResult::Win => 0,
                TeamResult::Loss => 1,
                TeamResult::Draw => 2,
            };
            counts[(j / games) as usize][k] += 1;
        }
        start = end;
        done(end);
    }
    let n = games as u32;
    Ok(controllers
        .iter()
        .zip(counts)
        .map(|((label, _), [w, l, d])| Record {
            label: label.clone(),
            games: n,
            wins: w,
            losses: l,
            draws: d,
            wins_ci: wilson(w, n, 1.96),
            losses_ci: wilson(l, n, 1.96),
            draws_ci: wilson(d, n, 1.96),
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
    fn records_do_not_depend_on_the_batches_games_are_played_in() {
        let cfg = crate::config::Config::default().validated().unwrap();
        let world = crate::world::resolve("07").unwrap();
        let net = crate::player::parse("random:3", &cfg.net).unwrap();
        let entrants =
            [("kb".to_string(), Controller::Kb), ("net".to_string(), net), ("idle".to_string(), Controller::Idle)];
        let cpu = crate::backend::cpu::CpuBackend::new(Some(2)).unwrap();
        let whole = tournament_in_chunks(&cfg, &world, &entrants, &Controller::Kb, 13, 5, &cpu, 1000, &|_| {}).unwrap();
        assert_eq!(whole.iter().map(|r| r.wins + r.losses + r.draws).collect::<Vec<_>>(), [13, 13, 13]);
        assert!(whole.iter().any(|r| r.wins > 0) && whole.iter().any(|r| r.draws > 0), "{whole:?}");
        for chunk in [1, 4, 13, 38] {
            let seen = std::cell::RefCell::new(Vec::new());
            let r = tournament_in_chunks(&cfg, &world, &entrants, &Controller::Kb, 13, 5, &cpu, chunk, &|n| {
                seen.borrow_mut().push(n)
            })
            .unwrap();
            assert_eq!(r, whole, "batches of {chunk}");
            let seen = seen.into_inner();
            assert_eq!(seen.len() as u64, 39u64.div_ceil(chunk));
            assert_eq!(seen.last(), Some(&39));
        }
        assert!(tournament_in_chunks(&cfg, &world, &entrants, &Controller::Kb, 1 << 32, 5, &cpu, 7, &|_| {}).is_err());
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
