//! Who plays whom in a generation: the paper's random pairs and coevolution's distinct peers and
//! hall-of-fame opponents, every game in a reciprocal pair.

use super::{Evolution, Pairing, STREAM_HALL, STREAM_PAIR};
use crate::config::Method;
use crate::game::{Controller, GameSpec};
use crate::rng::Rng;

impl Evolution {
    /// The games of the next generation, in reciprocal pairs (games 2k and 2k+1 share start and layout,
    /// colours swapped). In `who`, an index at or past the population size is a hall-of-fame opponent.
    pub fn pairing(&self) -> Pairing {
        match self.cfg.evolve.method {
            Method::Paper => self.paper_pairing(),
            Method::Coevolution => self.coevolution_pairing(),
        }
    }

    /// The pairing stream of the next generation and a seeded shuffle of the population drawn from it
    /// first (Fisher–Yates); both methods pair from it.
    fn shuffled(&self) -> (Rng, Vec<usize>) {
        let mut rng = Rng::new(self.gen_seed(), STREAM_PAIR);
        let mut order: Vec<usize> = (0..self.population.len()).collect();
        for i in (1..order.len()).rev() {
            let j = rng.below(i as u64 + 1) as usize;
            order.swap(i, j);
        }
        (rng, order)
    }

    /// The paper's games: pairs (2p, 2p+1) of a seeded shuffle, each pair a reciprocal pair on one start
    /// (and one layout, where the stage has several).
    fn paper_pairing(&self) -> Pairing {
        let layouts = self.stage_world_count() as u64;
        let n = self.population.len();
        let (mut rng, order) = self.shuffled();
        let mut specs = Vec::with_capacity(n);
        let mut who = Vec::with_capacity(n);
        for p in 0..n / 2 {
            let (a, b) = (order[2 * p], order[2 * p + 1]);
            for _ in 0..self.cfg.evolve.pairs_per_generation {
                let start_seed = rng.next_u64();
                let world = if layouts > 1 { rng.below(layouts) as usize } else { 0 };
                let net = |i: usize| Controller::Net(self.population[i].clone());
                specs.push(GameSpec { world, start_seed, red: net(a), green: net(b) });
                specs.push(GameSpec { world, start_seed, red: net(b), green: net(a) });
                who.push((a, b));
                who.push((b, a));
            }
        }
        (specs, who)
    }

    /// The hall-of-fame entries the next generation plays against (indices into `hall`): drawn
    /// uniformly, without repeats while the hall has enough entries. None in generation 1.
    pub fn hall_draw(&self) -> Vec<usize> {
        let k = (self.cfg.coevolution.hall_opponents as usize).min(self.hall.len());
        let mut rng = Rng::new(self.gen_seed(), STREAM_HALL);
        let mut picked: Vec<usize> = Vec::with_capacity(k);
        while picked.len() < k {
            let i = rng.below(self.hall.len() as u64) as usize;
            if !picked.contains(&i) {
                picked.push(i);
            }
        }
        picked
    }

    /// Coevolution's games. Peers: `coevolution.peers` rounds of the circle method of round-robin
    /// scheduling over a seeded shuffle (slot 0 fixed, the others rotated by one each round; slot i meets
    /// slot n−1−i), so every individual meets that many distinct peers, one reciprocal pair each on its
    /// own start. Hall: every individual plays one reciprocal pair against each drawn hall entry, all on
    /// the same start per entry, so their records against it compare.
    fn coevolution_pairing(&self) -> Pairing {
        let layouts = self.stage_world_count() as u64;
        let n = self.population.len();
        let (mut rng, order) = self.shuffled();
        let peers = self.cfg.coevolution.peers as usize;
        let drawn = self.hall_draw();
        let mut specs = Vec::with_capacity(n * (peers + 2 * drawn.len()));
        let mut who = Vec::with_capacity(specs.capacity());
        let ctrl = |i: usize| {
            if i < n {
                Controller::Net(self.population[i].clone())
            } else {
                Controller::Net(self.hall[drawn[i - n]].genome.clone())
            }
        };
        let mut push = |a: usize, b: usize, world: usize, start_seed: u64| {
            specs.push(GameSpec { world, start_seed, red: ctrl(a), green: ctrl(b) });
            specs.push(GameSpec { world, start_seed, red: ctrl(b), green: ctrl(a) });
            who.push((a, b));
            who.push((b, a));
        };
        let slot = |r: usize, k: usize| if k == 0 { order[0] } else { order[1 + (k - 1 + r) % (n - 1)] };
        for r in 0..peers {
            for i in 0..n / 2 {
                let start_seed = rng.next_u64();
                let world = if layouts > 1 { rng.below(layouts) as usize } else { 0 };
                push(slot(r, i), slot(r, n - 1 - i), world, start_seed);
            }
        }
        for j in 0..drawn.len() {
            let start_seed = rng.next_u64();
            let world = if layouts > 1 { rng.below(layouts) as usize } else { 0 };
            for i in 0..n {
                push(i, n + j, world, start_seed);
            }
        }
        (specs, who)
    }
}
