//! Diversity of a population (a `generations.csv` measurement of coevolution runs; never used by
//! selection): genotypic — the share of distinct genomes and the mean distance between genomes — and
//! behavioural — the spread of how far individuals' robots travel from their starts.

use super::fitness::GameRecord;
use crate::net::Genome;
use crate::rng::Rng;
use std::collections::{HashMap, HashSet};
use std::sync::Arc;

/// Pairs of genomes sampled for the mean distance (all pairs when there are fewer).
pub const DISTANCE_PAIRS: usize = 256;
const STREAM_DIVERSITY: u64 = 0x44495645;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Diversity {
    /// Distinct genomes / population size, in (0, 1].
    pub distinct: f64,
    /// Mean [`distance`] over sampled pairs of individuals.
    pub distance: f64,
    /// Standard deviation over individuals of their mean best-robot distance from the start (units).
    pub spread: f64,
}

/// A distance between two genomes: the sum over connections (from, to) of |w_a − w_b| (a connection
/// that one lacks counts with weight 0), plus 1 per hidden neuron of difference. Identical genomes are
/// at 0; it is symmetric.
pub fn distance(a: &Genome, b: &Genome) -> f64 {
    let wa: HashMap<(u32, u32), i32> = a.connections.iter().map(|c| ((c.from, c.to), c.weight)).collect();
    let mut d: i64 = 0;
    let mut seen = HashSet::new();
    for c in &b.connections {
        d += (c.weight as i64 - *wa.get(&(c.from, c.to)).unwrap_or(&0) as i64).abs();
        seen.insert((c.from, c.to));
    }
    for c in a.connections.iter().filter(|c| !seen.contains(&(c.from, c.to))) {
        d += (c.weight as i64).abs();
    }
    d as f64 / crate::fixed::VAL_ONE as f64 + a.hidden.abs_diff(b.hidden) as f64
}

/// The population's diversity from its genomes and its games' records (seeded pair sample).
pub fn measure(population: &[Arc<Genome>], records: &[Vec<GameRecord>], seed: u64) -> Diversity {
    let n = population.len();
    let distinct = population.iter().map(|g| &**g).collect::<HashSet<&Genome>>().len() as f64 / n as f64;
    let all = n * (n - 1) / 2;
    let pairs: Vec<(usize, usize)> = if all <= DISTANCE_PAIRS {
        (0..n).flat_map(|i| (i + 1..n).map(move |j| (i, j))).collect()
    } else {
        let mut rng = Rng::new(seed, STREAM_DIVERSITY);
        (0..DISTANCE_PAIRS)
            .map(|_| {
                let i = rng.below(n as u64) as usize;
                let j = (i + 1 + rng.below(n as u64 - 1) as usize) % n;
                (i, j)
            })
            .collect()
    };
    let distance =
        pairs.iter().map(|&(i, j)| distance(&population[i], &population[j])).sum::<f64>() / pairs.len().max(1) as f64;
    let means: Vec<f64> =
        records.iter().map(|r| r.iter().map(|g| g.distance).sum::<f64>() / r.len().max(1) as f64).collect();
    let mu = means.iter().sum::<f64>() / means.len().max(1) as f64;
    let spread = (means.iter().map(|m| (m - mu).powi(2)).sum::<f64>() / means.len().max(1) as f64).sqrt();
    Diversity { distinct, distance, spread }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clones_have_no_diversity_and_mutants_some() {
        let g = Arc::new(Genome::random_default(3));
        let clones = vec![g.clone(); 6];
        let rec = |d: f64| GameRecord {
            result: crate::result::TeamResult::Draw,
            distance: d,
            stuck: false,
            saturated: false,
            capture_step: 0,
            approach: 1.0,
        };
        let same = vec![vec![rec(2.0), rec(4.0)]; 6];
        let d = measure(&clones, &same, 1);
        assert_eq!((d.distinct, d.distance, d.spread), (1.0 / 6.0, 0.0, 0.0));
        let mixed: Vec<Arc<Genome>> = (0..6).map(|i| Arc::new(Genome::random_default(i))).collect();
        let varied: Vec<Vec<GameRecord>> = (0..6).map(|i| vec![rec(i as f64), rec(i as f64)]).collect();
        let d = measure(&mixed, &varied, 1);
        assert_eq!(d.distinct, 1.0);
        assert!(d.distance > 1.0, "{d:?}");
        // means 0..5: population standard deviation sqrt(35/12)
        assert!((d.spread - (35.0f64 / 12.0).sqrt()).abs() < 1e-12);
        assert_eq!(distance(&mixed[0], &mixed[1]), distance(&mixed[1], &mixed[0]));
    }
}
