//! The paper method's champion: the member of the final population (or the fittest genome so far) with
//! the best record in a validation tournament against kb in world 07, and which rule a run uses
//! (coevolution's kb-free panel is [`super::panel`]).

use super::Evolution;
use crate::backend::Backend;
use crate::config::{ChampionRule, Config, Method};
use crate::game::Controller;
use crate::net::Genome;
use anyhow::Result;
use std::sync::Arc;

/// The seed of the validation starts (the evaluation tournament's are seed 240 in `eval-maze`).
pub const CHAMPION_SEED: u64 = 7;
/// The validation world: the training world 07-maze, whatever the schedule.
pub const CHAMPION_WORLD: usize = 6;
/// At most this many validation games per batch (plus one candidate's when a candidate has more).
pub const CHAMPION_BATCH_GAMES: usize = 65_536;

/// Which candidate won the validation tournament, and its record there.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Champion {
    /// The generation the candidates were taken from (the run's last).
    pub generation: u32,
    /// `population[i]` (rank order of the last selection: survivors first) or `best`.
    pub candidate: String,
    pub world: String,
    pub seed: u64,
    pub games: u32,
    pub wins: u32,
    pub losses: u32,
    pub draws: u32,
    /// Whom the candidates played: "kb", or the champion panel of a coevolution run.
    #[serde(default = "kb_label")]
    pub against: String,
}

fn kb_label() -> String {
    "kb".into()
}

/// The run's champion. `best.json` is the fittest individual of one generation: two games against one
/// peer, often won by a lucky start. Here every member of the final population and the fittest genome
/// so far play `evolve.champion_games` games against the knowledge-based controller on a validation set
/// of starts in world 07 (seed [`CHAMPION_SEED`], colours alternating), and the best record — most wins
/// minus losses, then most wins, then the earlier candidate — is the champion. The evaluation tournament
/// (`eval-maze`, seed 240) is never used to choose. Candidates play in batches of up to
/// [`CHAMPION_BATCH_GAMES`] games.
pub fn pick_champion(e: &Evolution, backend: &dyn Backend) -> Result<Option<(Champion, Arc<Genome>)>> {
    pick_champion_batched(e, backend, CHAMPION_BATCH_GAMES)
}

/// [`pick_champion`] with at most `batch_games` games per batch (at least one candidate's).
pub fn pick_champion_batched(
    e: &Evolution,
    backend: &dyn Backend,
    batch_games: usize,
) -> Result<Option<(Champion, Arc<Genome>)>> {
    let games = e.cfg.evolve.champion_games as usize;
    if games == 0 || e.population.is_empty() {
        return Ok(None);
    }
    let mut cands: Vec<(String, Arc<Genome>)> =
        e.population.iter().enumerate().map(|(i, g)| (format!("population[{i}]"), g.clone())).collect();
    if let Some(b) = &e.best {
        cands.push(("best".into(), b.genome.clone()));
    }
    let ctrls: Vec<(String, Controller)> = cands.iter().map(|(l, g)| (l.clone(), Controller::Net(g.clone()))).collect();
    let world = &e.worlds[CHAMPION_WORLD];
    // in batches of at most `batch_games` games, so a population of 100,000 does not build one
    // batch of 12 million (a game's result does not depend on its batch)
    let per = (batch_games / games).max(1);
    let mut recs = Vec::with_capacity(ctrls.len());
    for chunk in ctrls.chunks(per) {
        recs.extend(crate::eval::tournament(&e.cfg, world, chunk, &Controller::Kb, games, CHAMPION_SEED, backend)?);
    }
    let score = |r: &crate::eval::Record| (r.wins as i64 - r.losses as i64, r.wins);
    // max_by keeps the last of equals: scan in reverse so the earliest candidate wins ties
    let (i, r) = recs.iter().enumerate().rev().max_by(|a, b| score(a.1).cmp(&score(b.1))).expect("candidates");
    let c = Champion {
        generation: e.generation,
        candidate: cands[i].0.clone(),
        world: world.name.clone(),
        seed: CHAMPION_SEED,
        games: r.games,
        wins: r.wins,
        losses: r.losses,
        draws: r.draws,
        against: kb_label(),
    };
    Ok(Some((c, cands[i].1.clone())))
}

/// How a run's champion is chosen: the paper method always validates against kb.
pub fn champion_rule(cfg: &Config) -> ChampionRule {
    match cfg.evolve.method {
        Method::Paper => ChampionRule::Kb,
        Method::Coevolution => cfg.coevolution.champion,
    }
}
