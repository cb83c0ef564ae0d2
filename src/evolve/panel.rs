//! Choosing without kb: the champion panel (a sampled master tournament) that picks `champion.json`
//! of a coevolution run, and the progress measurements of `generations.csv`.
//!
//! The panel plays in world 7's training layouts (or its own generated mazes), the progress games in
//! 07-maze, both on their own fixed starts: never the evaluation world
//! (`eval-maze`) or the evaluation tournament's starts (seed 240).

use super::champion::Champion;
use super::matches::{self, Match};
use super::{Evolution, Progress};
use crate::backend::Backend;
use crate::game::Controller;
use crate::net::Genome;
use crate::rng::derive;
use anyhow::Result;
use std::sync::Arc;

/// Seed of the panel's starts (first round; the final round uses `PANEL_SEED + 1`).
pub const PANEL_SEED: u64 = 0x50414e45;
/// Seed of the progress measurements' starts.
pub const PROGRESS_SEED: u64 = 0x50524f47;

/// The panel: generation champions evenly spaced over the run (indices into `e.hall`).
pub fn panel(e: &Evolution) -> Vec<usize> {
    super::hall::spaced(e.hall.len(), e.cfg.coevolution.panel_size as usize)
}

/// Every candidate against every panel member, `pairs` reciprocal pairs each; per candidate its
/// record. Starts depend on the panel member and the pair only, so every candidate plays the same games.
fn against_panel(
    e: &Evolution,
    cands: &[Arc<Genome>],
    panel: &[usize],
    pairs: usize,
    seed: u64,
    backend: &dyn Backend,
) -> Result<Vec<matches::Wld>> {
    let worlds = e.panel_worlds();
    let layouts = worlds.len();
    let mut ms = Vec::with_capacity(cands.len() * panel.len() * pairs);
    for c in cands {
        for (m, &h) in panel.iter().enumerate() {
            for p in 0..pairs {
                let k = (m * pairs + p) as u64;
                ms.push(Match {
                    a: Controller::Net(c.clone()),
                    b: Controller::Net(e.hall[h].genome.clone()),
                    world: k as usize % layouts,
                    start_seed: derive(seed, k),
                });
            }
        }
    }
    let recs = matches::play(&e.cfg, &worlds, &ms, backend)?;
    Ok(recs.chunks(panel.len() * pairs).map(matches::total).collect())
}

/// The kb-free champion: the final population and every hall-of-fame entry play `panel_pairs`
/// reciprocal pairs against each panel member; the `finalists` best (wins − losses, then wins, then
/// the earlier candidate) play four times as many more on other starts, and the best total is the
/// champion. Its record in `Champion` is the total over both rounds.
pub fn pick_champion(e: &Evolution, backend: &dyn Backend) -> Result<Option<(Champion, Arc<Genome>)>> {
    let panel = panel(e);
    if panel.is_empty() {
        return Ok(None);
    }
    let c = &e.cfg.coevolution;
    let mut cands: Vec<(String, Arc<Genome>)> =
        e.population.iter().enumerate().map(|(i, g)| (format!("population[{i}]"), g.clone())).collect();
    cands.extend(e.hall.iter().map(|h| (format!("hall[{}]", h.generation), h.genome.clone())));
    let genomes: Vec<Arc<Genome>> = cands.iter().map(|c| c.1.clone()).collect();
    let first = against_panel(e, &genomes, &panel, c.panel_pairs as usize, PANEL_SEED, backend)?;
    let score = |r: &matches::Wld| (r[0] as i64 - r[1] as i64, r[0]);
    let mut order: Vec<usize> = (0..cands.len()).collect();
    // stable: equal scores keep the earlier candidate first
    order.sort_by(|&a, &b| score(&first[b]).cmp(&score(&first[a])));
    order.truncate(c.finalists as usize);
    let finalists: Vec<Arc<Genome>> = order.iter().map(|&i| genomes[i].clone()).collect();
    let second = against_panel(e, &finalists, &panel, 4 * c.panel_pairs as usize, PANEL_SEED + 1, backend)?;
    let totals: Vec<matches::Wld> = order.iter().zip(&second).map(|(&i, r)| matches::total([&first[i], r])).collect();
    let best = (0..order.len())
        .rev()
        .max_by(|&a, &b| score(&totals[a]).cmp(&score(&totals[b])).then(order[b].cmp(&order[a])))
        .expect("finalists");
    let (i, r) = (order[best], totals[best]);
    let games = r.iter().sum();
    let champion = Champion {
        generation: e.generation,
        candidate: cands[i].0.clone(),
        world: match e.panel_worlds().as_slice() {
            [one] => one.name.clone(),
            many => format!(
                "{} layouts: {}",
                many.len(),
                many.iter().map(|w| w.name.as_str()).collect::<Vec<_>>().join(" ")
            ),
        },
        seed: PANEL_SEED,
        games,
        wins: r[0],
        losses: r[1],
        draws: r[2],
        against: format!(
            "panel of {} champions (generations {})",
            panel.len(),
            panel.iter().map(|&h| e.hall[h].generation.to_string()).collect::<Vec<_>>().join(" ")
        ),
    };
    Ok(Some((champion, cands[i].1.clone())))
}

/// The latest generation champion's records: `progress_games` games against kb, colours alternating,
/// and as many against earlier champions (game i against the champion of the i-th of up to
/// `progress_games / 2` earlier generations evenly spaced, reciprocal pairs), all in 07-maze.
pub fn progress(e: &Evolution, backend: &dyn Backend) -> Result<Option<Progress>> {
    let Some(current) = e.hall.last() else { return Ok(None) };
    let games = e.cfg.coevolution.progress_games as usize;
    let me = Controller::Net(current.genome.clone());
    let world = std::slice::from_ref(&e.worlds[super::champion::CHAMPION_WORLD]);
    let mut ms: Vec<Match> = (0..games / 2)
        .map(|k| Match { a: me.clone(), b: Controller::Kb, world: 0, start_seed: derive(PROGRESS_SEED, k as u64) })
        .collect();
    let earlier = super::hall::spaced(e.hall.len() - 1, games / 2);
    for k in 0..games / 2 {
        if !earlier.is_empty() {
            let h = earlier[k % earlier.len()];
            ms.push(Match {
                a: me.clone(),
                b: Controller::Net(e.hall[h].genome.clone()),
                world: 0,
                start_seed: derive(PROGRESS_SEED + 1, k as u64),
            });
        }
    }
    let recs = matches::play(&e.cfg, world, &ms, backend)?;
    let past = if earlier.is_empty() { [0; 3] } else { matches::total(&recs[games / 2..]) };
    Ok(Some(Progress { kb: matches::total(&recs[..games / 2]), past }))
}
