//! Evolution (docs/DESIGN.md, "Fitness and evolution"; the paper's §3): each generation the population is paired at random, each pair
//! plays a reciprocal pair of games (same start, colours swapped) — all games of a generation in one
//! batch through the [`Backend`] — then the bimodal fitness ranks it, the fittest half survives and each
//! survivor's mutated offspring replaces one of the least-fit half.
//!
//! That is the paper's method (`evolve.method = "paper"`). The coevolution method (the default) plays
//! each individual against several distinct peers and a sample of the hall of fame, and may share
//! fitness among the individuals that beat the same opponent ([`fitness::coevolution_fitness`]).
//!
//! Every random choice of generation g comes from streams seeded by (seed, g), so a run resumed from a
//! checkpoint after generation g continues exactly as an uninterrupted one.

pub mod ancestry;
pub mod champion;
pub mod checkpoint;
pub mod diversity;
pub mod fitness;
pub mod hall;
pub mod matches;
pub mod mirror;
pub mod mutate;
pub mod pairing;
pub mod panel;
pub mod run;

use crate::backend::Backend;
use crate::config::{Config, Method, NetworkKind, ValidConfig};
use crate::game::{Batch, GameSpec, Outcome};
use crate::net::Genome;
use crate::result::Winner;
use crate::result::{GREEN, RED};
use crate::rng::{derive, Rng};
use crate::world::World;
use anyhow::Result;
use diversity::Diversity;
use fitness::{GameRecord, PairRecord};
use hall::HallEntry;
use rayon::prelude::*;
use std::borrow::Cow;
use std::sync::Arc;
use std::time::Instant;

const STREAM_INIT: u64 = 0x494e4954;
const STREAM_PAIR: u64 = 0x50414952;
const STREAM_RANK: u64 = 0x52414e4b;
const STREAM_MUTATE: u64 = 0x4d555441;
const STREAM_HALL: u64 = 0x48414c4c;
const STREAM_MAZES: u64 = 0x4d415a53;
const STREAM_PANEL: u64 = 0x50414e4c;
/// Generated mazes the champion panel plays in when the run trains on generated mazes.
pub const PANEL_MAZES: u64 = 8;

pub use crate::config::Mode;

/// The fittest individual seen so far.
#[derive(Debug, Clone, PartialEq)]
pub struct Best {
    pub generation: u32,
    pub world: usize,
    pub fitness: f64,
    pub genome: Arc<Genome>,
}

/// One generation's record (a row of `generations.csv`).
#[derive(Debug, Clone, PartialEq)]
pub struct GenerationStats {
    /// 1-based generation number.
    pub generation: u32,
    pub world: String,
    pub best: f64,
    pub mean: f64,
    pub worst: f64,
    /// Games with a winner.
    pub wins: u32,
    pub draws: u32,
    pub games: u32,
    pub seconds: f64,
    pub robot_steps: u64,
    /// The population graduated to the next world after this generation.
    pub graduated: bool,
    /// Coevolution runs: the population's diversity before selection.
    pub diversity: Option<Diversity>,
    /// Coevolution runs, every `coevolution.progress_every` generations: the generation champion's
    /// records on fixed validation starts (measurement only).
    pub progress: Option<Progress>,
}

/// A generation champion's records against kb and against earlier generations' champions (the
/// champion's wins, losses, draws), on fixed starts in 07-maze. Never used by selection.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    pub kb: [u32; 3],
    pub past: [u32; 3],
}

/// A generation's games, scored: per individual its fitness and its two games' records.
#[derive(Debug, Clone)]
pub struct Evaluation {
    pub fitness: Vec<f64>,
    pub records: Vec<Vec<GameRecord>>,
    pub wins: u32,
    pub draws: u32,
    pub games: u32,
    pub robot_steps: u64,
}

/// A generation's games (world indices into [`Evolution::stage_worlds`]) and, per game, its two
/// individuals (red, green).
pub type Pairing = (Vec<GameSpec>, Vec<(usize, usize)>);

/// The state of a run between generations: everything a checkpoint holds.
#[derive(Debug, Clone)]
pub struct Evolution {
    pub cfg: ValidConfig,
    /// The seven training worlds.
    pub worlds: Vec<World>,
    /// The layouts of the last stage (world 7): `evolve.maze_layouts` of them.
    pub layouts: Vec<World>,
    /// Generations completed.
    pub generation: u32,
    /// Index into `worlds` of the next generation's world.
    pub world: usize,
    pub population: Vec<Arc<Genome>>,
    pub best: Option<Best>,
    /// The first generation in which an individual won both its games.
    pub first_win_win: Option<u32>,
    pub graduations: u32,
    /// Every finished generation's champion, generation 1 first.
    pub hall: Vec<HallEntry>,
}

impl Evolution {
    /// A fresh run: a random initial population from `cfg.evolve.seed`.
    pub fn new(cfg: &ValidConfig, worlds: Vec<World>) -> Result<Evolution> {
        anyhow::ensure!(worlds.len() == 7, "evolution needs the seven training worlds, got {}", worlds.len());
        let mode = cfg.evolve.mode;
        let e = &cfg.evolve;
        let population = (0..e.population as u64)
            .map(|i| {
                let mut rng = Rng::new(derive(e.seed, i), STREAM_INIT);
                let mut g = if sector_variation(cfg) {
                    let mut g = Genome { hidden: 0, connections: Vec::new() };
                    for _ in 0..cfg.coevolution.initial_sector_mutations {
                        mutate::perturb_sectors(&mut g, &mut rng, cfg.mutation.sector_sigma, &cfg.net);
                    }
                    g
                } else {
                    Genome::random_initial(&mut rng, e.initial_hidden_max as usize, e.initial_connections as usize)
                };
                for c in &e.initial_wiring {
                    g.wire_class(&mut rng, c.index());
                }
                Arc::new(g)
            })
            .collect();
        Ok(Evolution {
            cfg: cfg.clone(),
            layouts: crate::world::maze_layouts()[..e.maze_layouts as usize].to_vec(),
            worlds,
            generation: 0,
            world: if mode == Mode::AllInOne { 6 } else { 0 },
            population,
            best: None,
            first_win_win: None,
            graduations: 0,
            hall: Vec::new(),
        })
    }

    /// The seed of every random choice of the next generation (pairing, starts, ties, mutation), each
    /// drawn from its own stream.
    fn gen_seed(&self) -> u64 {
        derive(self.cfg.evolve.seed, self.generation as u64)
    }

    /// The worlds the next generation plays in: the current stage's world, or in the last stage every
    /// layout of world 7 in use, or (`coevolution.generated_mazes` > 0) that many mazes generated for
    /// this generation alone.
    pub fn stage_worlds(&self) -> Cow<'_, [World]> {
        let last = self.world == self.worlds.len() - 1;
        let generated = self.generated_mazes();
        if last && generated > 0 {
            let seed = derive(self.gen_seed(), STREAM_MAZES);
            let shapes = self.cfg.coevolution.maze_shapes;
            Cow::Owned(
                (0..generated as u64)
                    .map(|k| crate::maze::generate_shaped(derive(seed, k), shapes.varied(k)))
                    .collect(),
            )
        } else if last && self.layouts.len() > 1 {
            Cow::Borrowed(&self.layouts)
        } else {
            Cow::Borrowed(std::slice::from_ref(&self.worlds[self.world]))
        }
    }

    /// How many worlds [`Evolution::stage_worlds`] holds, without generating them.
    pub fn stage_world_count(&self) -> usize {
        let last = self.world == self.worlds.len() - 1;
        match self.generated_mazes() {
            k if last && k > 0 => k as usize,
            _ if last => self.layouts.len().max(1),
            _ => 1,
        }
    }

    /// Generated training mazes per generation: `coevolution.generated_mazes` in coevolution, else 0.
    fn generated_mazes(&self) -> u32 {
        match self.cfg.evolve.method {
            Method::Coevolution => self.cfg.coevolution.generated_mazes,
            Method::Paper => 0,
        }
    }

    /// The worlds of the champion panel: the training layouts of world 7, or with generated mazes
    /// [`PANEL_MAZES`] generated for the run's panel alone (fixed over the run, none of them a training
    /// generation's).
    pub fn panel_worlds(&self) -> Vec<World> {
        if self.generated_mazes() > 0 {
            let seed = derive(self.cfg.evolve.seed, STREAM_MAZES ^ STREAM_PANEL);
            let shapes = self.cfg.coevolution.maze_shapes;
            (0..PANEL_MAZES).map(|k| crate::maze::generate_shaped(derive(seed, k), shapes.varied(k))).collect()
        } else {
            self.layouts.clone()
        }
    }

    /// Play the next generation's games and score every individual (nothing changes yet).
    pub fn evaluate(&self, backend: &dyn Backend) -> Result<Evaluation> {
        let (specs, who) = self.pairing();
        let batch = Batch::new(&self.cfg, &self.stage_worlds(), &specs)?;
        let outcomes = backend.play_outcomes(batch)?;
        Ok(self.score(&specs, &who, &outcomes))
    }

    /// Score the next generation from the outcomes of its games ([`Evolution::pairing`]'s `specs` and
    /// `who`, in order).
    pub fn score(&self, specs: &[GameSpec], who: &[(usize, usize)], outcomes: &[Outcome]) -> Evaluation {
        match self.cfg.evolve.method {
            Method::Paper => self.paper_score(specs, who, outcomes),
            Method::Coevolution => self.coevolution_score(who, outcomes),
        }
    }

    /// Robot-steps the games played (both teams' robots, every step).
    fn robot_steps(&self, outcomes: &[Outcome]) -> u64 {
        outcomes.iter().map(|o| o.step as u64).sum::<u64>() * 2 * self.cfg.game.team_size as u64
    }

    /// Coevolution's scores: every individual's pairs, then [`fitness::coevolution_fitness`].
    fn coevolution_score(&self, who: &[(usize, usize)], outcomes: &[Outcome]) -> Evaluation {
        let n = self.population.len();
        let robot_steps = self.robot_steps(outcomes);
        let mut pairs: Vec<Vec<PairRecord>> = vec![Vec::new(); n];
        for (k, pair) in outcomes.chunks(2).enumerate() {
            let (a, b) = who[2 * k];
            // game 2k: a red, b green; game 2k+1: b red, a green
            let rec = |team_first: usize| [pair[0].team(team_first), pair[1].team(1 - team_first)];
            if a < n {
                pairs[a].push(PairRecord { opponent: b, games: rec(0) });
            }
            if b < n {
                pairs[b].push(PairRecord { opponent: a, games: rec(1) });
            }
        }
        let draws = outcomes.iter().filter(|o| o.winner() == Winner::Draw).count() as u32;
        // D is the same in every world of a stage (all of world 7's layouts and generated mazes are 24 × 18)
        let d_min = self.worlds[self.world].min_competence_distance();
        let (f, c) = (&self.cfg.fitness, &self.cfg.coevolution);
        let fitness = fitness::coevolution_fitness(&pairs, d_min, f, c, self.cfg.game.max_steps);
        let records = pairs.iter().map(|ps| ps.iter().flat_map(|p| p.games).collect()).collect();
        let games = outcomes.len() as u32;
        Evaluation { fitness, records, wins: games - draws, draws, games, robot_steps }
    }

    /// The paper's scores: Table 1 over each individual's pairs, or mode 1.
    fn paper_score(&self, specs: &[GameSpec], who: &[(usize, usize)], outcomes: &[Outcome]) -> Evaluation {
        let worlds = self.stage_worlds();
        let robot_steps = self.robot_steps(outcomes);
        let n = self.population.len();
        let mut records: Vec<Vec<GameRecord>> =
            vec![Vec::with_capacity(2 * self.cfg.evolve.pairs_per_generation as usize); n];
        let (mut wins, mut draws) = (0u32, 0u32);
        for (o, &(red, green)) in outcomes.iter().zip(who) {
            records[red].push(o.team(RED));
            records[green].push(o.team(GREEN));
            if o.winner() == Winner::Draw {
                draws += 1;
            } else {
                wins += 1;
            }
        }
        // all games of an individual are against one opponent; D is the same in every layout of a stage
        let mut d_min = vec![0.0; n];
        for (s, &(red, green)) in specs.iter().zip(who) {
            d_min[red] = worlds[s.world].min_competence_distance();
            d_min[green] = d_min[red];
        }
        let fitness =
            records.par_iter().zip(&d_min).map(|(r, &d)| fitness::fitness_pairs(r, d, &self.cfg.fitness)).collect();
        Evaluation { fitness, records, wins, draws, games: outcomes.len() as u32, robot_steps }
    }

    /// Play one generation, rank, select and reproduce. Returns the generation's record.
    pub fn step(&mut self, backend: &dyn Backend) -> Result<GenerationStats> {
        let t0 = Instant::now();
        let ev = self.evaluate(backend)?;
        Ok(self.advance(ev, t0))
    }

    /// Rank the scored generation, select and reproduce, move on in the schedule.
    pub fn advance(&mut self, ev: Evaluation, t0: Instant) -> GenerationStats {
        let Evaluation { fitness: fit, records, wins, draws, games, robot_steps } = ev;
        let n = self.population.len();
        let gen_seed = self.gen_seed();
        let ranked = rank(&fit, gen_seed);

        let (best_f, worst_f) = (fit[ranked[0]], fit[ranked[n - 1]]);
        let mean = fit.iter().sum::<f64>() / n as f64;
        let generation = self.generation + 1;
        if self.best.as_ref().is_none_or(|b| best_f >= b.fitness) {
            self.best = Some(Best {
                generation,
                world: self.world,
                fitness: best_f,
                genome: self.population[ranked[0]].clone(),
            });
        }
        if self.first_win_win.is_none() && records.iter().any(|r| r.chunks(2).any(|p| p[0].won() && p[1].won())) {
            self.first_win_win = Some(generation);
        }
        let diversity = (self.cfg.evolve.method == Method::Coevolution)
            .then(|| diversity::measure(&self.population, &records, gen_seed));
        let world_name = self.worlds[self.world].name.clone();
        self.hall.push(HallEntry {
            generation,
            world: world_name.clone(),
            fitness: best_f,
            genome: self.population[ranked[0]].clone(),
        });

        // the fittest half survives, in rank order; survivor i's offspring replaces a least-fit one
        let half = n / 2;
        let (m, caps) = (&self.cfg.mutation, &self.cfg.net);
        let sector = sector_variation(&self.cfg);
        let offspring: Vec<Arc<Genome>> = ranked[..half]
            .par_iter()
            .enumerate()
            .map(|(i, &p)| {
                let mut rng = Rng::new(derive(gen_seed, i as u64), STREAM_MUTATE);
                Arc::new(if sector {
                    let mut g = (*self.population[p]).clone();
                    let co = &self.cfg.coevolution;
                    // each draw made only where its option is on, so that runs without it keep their
                    // random streams
                    if co.role_rate > 0.0 && rng.chance(co.role_rate) {
                        mirror::perturb_role(&mut g, &mut rng, m.sector_sigma, caps);
                    } else if co.network != NetworkKind::Linear && rng.chance(co.hidden_rate) {
                        mirror::perturb_hidden(&mut g, &mut rng, m.sector_sigma, co.network, caps);
                    } else {
                        mutate::perturb_sectors(&mut g, &mut rng, m.sector_sigma, caps);
                    }
                    g
                } else {
                    mutate::mutate(&self.population[p], &mut rng, m, caps)
                })
            })
            .collect();
        let mut next: Vec<Arc<Genome>> = ranked[..half].iter().map(|&i| self.population[i].clone()).collect();
        next.extend(offspring);
        self.population = next;

        let graduated = self.cfg.evolve.mode == Mode::Incremental
            && wins as f64 >= self.cfg.evolve.graduation_fraction * games as f64;
        if graduated {
            self.world = (self.world + 1) % self.worlds.len();
            self.graduations += 1;
        }
        self.generation = generation;
        GenerationStats {
            generation,
            world: world_name,
            best: best_f,
            mean,
            worst: worst_f,
            wins,
            draws,
            games,
            seconds: t0.elapsed().as_secs_f64(),
            robot_steps,
            graduated,
            diversity,
            progress: None,
        }
    }
}

/// Whether a run makes its networks by sector-coherent mutations alone (`coevolution.variation`).
fn sector_variation(cfg: &Config) -> bool {
    cfg.evolve.method == Method::Coevolution && cfg.coevolution.variation == crate::config::Variation::Sector
}

/// Indices sorted by fitness, fittest first; ties broken by a seeded random key per individual.
pub fn rank(fit: &[f64], gen_seed: u64) -> Vec<usize> {
    let mut rng = Rng::new(gen_seed, STREAM_RANK);
    let keys: Vec<u64> = fit.iter().map(|_| rng.next_u64()).collect();
    let mut idx: Vec<usize> = (0..fit.len()).collect();
    idx.sort_by(|&a, &b| fit[b].total_cmp(&fit[a]).then(keys[b].cmp(&keys[a])));
    idx
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rank_orders_by_fitness_and_breaks_ties_by_seed() {
        let fit = [0.5, 3.0, -1.0, 0.5, 0.5, 3.0];
        let a = rank(&fit, 1);
        assert_eq!(a.len(), 6);
        let ranked: Vec<f64> = a.iter().map(|&i| fit[i]).collect();
        assert_eq!(ranked, vec![3.0, 3.0, 0.5, 0.5, 0.5, -1.0]);
        assert_eq!(a, rank(&fit, 1), "same seed, same order");
        // ties are broken differently by different seeds (some seed among a few)
        assert!((2..20).any(|s| rank(&fit, s) != a));
    }
}
