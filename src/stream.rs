//! Games played in chunks of bounded memory (`ctf play --games N` for any N): the totals, the median
//! capture step and the state hash that one batch of all the games would give, bit for bit, whatever
//! the chunk size.
//!
//! The state hash is FNV-1a over every game header, then every robot, then every neuron value of the
//! batch ([`Batch::state_hash`]); a chunk's games are the batch's games (each game's result does not
//! depend on its batch), but a header's `act_offset` counts from its chunk's start. So the hash is
//! taken in three passes over the chunks, each played again (runs are deterministic): the headers
//! with their offsets counted on across chunks, then the robots, then the neuron values. A request
//! that fits one chunk is never streamed (its caller plays it as one batch), so it keeps its hash;
//! a streamed one costs three plays instead of one, and memory for one chunk.

use crate::backend::Backend;
use crate::config::ValidConfig;
use crate::fixed::{fnv1a, FNV_OFFSET};
use crate::game::{Batch, Controller, Game, GameSpec, Robot};
use crate::result::Winner;
use crate::rng::derive;
use crate::world::World;
use anyhow::Result;

/// What `ctf play` reports of a streamed request.
#[derive(Debug, Clone, PartialEq)]
pub struct Totals {
    pub red_wins: u64,
    pub green_wins: u64,
    pub draws: u64,
    pub median_capture_step: Option<f64>,
    pub state_hash: u64,
    pub robot_steps: u64,
}

/// The games of one request: game i in `world` between `red` and `green` from `derive(seed, i)`.
pub struct Request<'a> {
    pub cfg: &'a ValidConfig,
    pub world: &'a World,
    pub red: &'a Controller,
    pub green: &'a Controller,
    pub seed: u64,
    pub games: u64,
}

impl Request<'_> {
    /// Game `i` of the request.
    pub fn spec(&self, i: u64) -> GameSpec {
        GameSpec { world: 0, start_seed: derive(self.seed, i), red: self.red.clone(), green: self.green.clone() }
    }

    fn play(&self, range: std::ops::Range<u64>, backend: &dyn Backend) -> Result<Batch> {
        let specs: Vec<GameSpec> = range.map(|i| self.spec(i)).collect();
        let mut b = Batch::new(self.cfg, std::slice::from_ref(self.world), &specs)?;
        backend.play(&mut b)?;
        Ok(b)
    }
}

/// The median of the capture steps counted in `hist` (step s `hist[s]` times), as `ctf play` takes it
/// of the sorted steps: the middle one, or the mean of the middle two.
fn median_of(hist: &[u64]) -> Option<f64> {
    let n: u64 = hist.iter().sum();
    let kth = |k: u64| {
        let mut seen = 0;
        hist.iter().position(|&c| {
            seen += c;
            seen > k
        })
    };
    match n {
        0 => None,
        n if n % 2 == 1 => kth(n / 2).map(|s| s as f64),
        n => Some((kth(n / 2 - 1)? + kth(n / 2)?) as f64 / 2.0),
    }
}

/// Play `r` in chunks of at most `chunk` games; `done(pass, chunks_done)` after each chunk of each of
/// the three passes (for a progress bar).
pub fn play_in_chunks(r: &Request, chunk: u64, backend: &dyn Backend, done: &dyn Fn(u32, u64)) -> Result<Totals> {
    let chunk = chunk.max(1);
    let ranges: Vec<std::ops::Range<u64>> =
        (0..r.games.div_ceil(chunk)).map(|c| c * chunk..((c + 1) * chunk).min(r.games)).collect();
    let mut hist = vec![0u64; r.cfg.game.max_steps as usize + 2];
    let (mut red_wins, mut green_wins, mut draws, mut robot_steps) = (0, 0, 0, 0);
    // pass 1: the outcomes, and the headers as one batch holds them (offsets wrap as u32, as no one
    // batch of more neuron values than that could be made)
    let mut h = FNV_OFFSET;
    let mut acts_before: u64 = 0;
    for (c, range) in ranges.iter().enumerate() {
        let b = r.play(range.clone(), backend)?;
        for o in b.outcomes() {
            match o.winner() {
                Winner::Red => red_wins += 1,
                Winner::Green => green_wins += 1,
                Winner::Draw => draws += 1,
            }
            if o.capture_step > 0 {
                let last = hist.len() - 1;
                hist[(o.capture_step as usize).min(last)] += 1;
            }
        }
        let shift = acts_before as u32;
        let games: Vec<Game> =
            b.games.iter().map(|g| Game { act_offset: g.act_offset.wrapping_add(shift), ..*g }).collect();
        h = fnv1a(bytemuck::cast_slice(&games), h);
        acts_before += b.activations.len() as u64;
        robot_steps += b.robot_steps();
        done(1, c as u64 + 1);
    }
    // pass 2: the robots (`goal_d2` left out, as `Batch::state_hash` leaves it)
    for (c, range) in ranges.iter().enumerate() {
        let b = r.play(range.clone(), backend)?;
        let robots: Vec<Robot> = b.robots.iter().map(|x| Robot { goal_d2: 0, ..*x }).collect();
        h = fnv1a(bytemuck::cast_slice(&robots), h);
        done(2, c as u64 + 1);
    }
    // pass 3: the neuron values
    for (c, range) in ranges.iter().enumerate() {
        let b = r.play(range.clone(), backend)?;
        h = fnv1a(bytemuck::cast_slice(&b.activations), h);
        done(3, c as u64 + 1);
    }
    Ok(Totals { red_wins, green_wins, draws, median_capture_step: median_of(&hist), state_hash: h, robot_steps })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::cpu::CpuBackend;

    #[test]
    fn chunks_of_any_size_give_one_batchs_totals_and_hash() {
        let cfg = crate::config::Config::default().validated().unwrap();
        let world = crate::world::resolve("07").unwrap();
        let net = crate::player::parse("random:3", &cfg.net).unwrap();
        let r = Request { cfg: &cfg, world: &world, red: &Controller::Kb, green: &net, seed: 11, games: 23 };
        let cpu = CpuBackend::new(Some(2)).unwrap();
        let whole = r.play(0..23, &cpu).unwrap();
        let results = whole.results();
        let mut caps: Vec<f64> = results.iter().filter_map(|x| x.capture_step.map(|s| s as f64)).collect();
        caps.sort_by(|a, b| a.total_cmp(b));
        for chunk in [1, 5, 7, 22, 23, 100] {
            let t = play_in_chunks(&r, chunk, &cpu, &|_, _| {}).unwrap();
            assert_eq!(t.state_hash, whole.state_hash(), "chunks of {chunk}");
            assert_eq!(t.robot_steps, whole.robot_steps());
            let count = |w: Winner| results.iter().filter(|x| x.outcome == w).count() as u64;
            assert_eq!(
                (t.red_wins, t.green_wins, t.draws),
                (count(Winner::Red), count(Winner::Green), count(Winner::Draw))
            );
            let n = caps.len();
            let want = (n > 0).then(|| if n % 2 == 1 { caps[n / 2] } else { (caps[n / 2 - 1] + caps[n / 2]) / 2.0 });
            assert_eq!(t.median_capture_step, want);
        }
        assert!(whole.games.iter().any(|g| g.capture_step > 0), "some games were won");
    }

    #[test]
    fn the_median_of_a_histogram_is_the_sorted_steps_median() {
        assert_eq!(median_of(&[0, 0, 0]), None);
        assert_eq!(median_of(&[0, 1, 0, 1]), Some(2.0));
        assert_eq!(median_of(&[0, 2, 0, 1]), Some(1.0));
        assert_eq!(median_of(&[0, 1, 1, 0, 1, 1]), Some(3.0));
    }
}
