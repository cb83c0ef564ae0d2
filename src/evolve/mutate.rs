//! Mutation-only reproduction (docs/DESIGN.md, "Networks"): weight perturbation, add/remove a connection, add a neuron by
//! splitting a connection, remove a neuron — always within the caps, always leaving a valid genome.
//!
//! Randomness is host-side and uses only `+ - * /` on f64 (exact IEEE operations) and the seeded PCG
//! stream, so the same seed mutates the same way on every machine: the normal deviate is the
//! Irwin–Hall sum of 12 uniforms, not a library sampler that needs `ln` or `cos`.

use crate::config::{MutationConfig, NetConfig};
use crate::fixed::VAL_ONE;
use crate::net::{Connection, Genome, BIAS, MAX_WEIGHT_Q, N_INPUTS, N_OUTPUTS};
use crate::rng::Rng;
use crate::sense::{CLASSES, SECTORS};

/// Approximately N(0, 1): the sum of 12 uniforms minus 6 (mean 0, variance 1, bounded by ±6).
pub fn normal(rng: &mut Rng) -> f64 {
    (0..12).map(|_| rng.unit()).sum::<f64>() - 6.0
}

/// Perturb each weight with probability `rate` by N(0, sigma), clamped to ±8. Returns how many changed.
pub fn perturb_weights(g: &mut Genome, rng: &mut Rng, rate: f64, sigma: f64) -> usize {
    let mut n = 0;
    for c in &mut g.connections {
        if rng.chance(rate) {
            let dw = (normal(rng) * sigma * VAL_ONE as f64).round() as i32;
            c.weight = (c.weight + dw).clamp(-MAX_WEIGHT_Q, MAX_WEIGHT_Q);
            n += 1;
        }
    }
    n
}

/// A random weight for a new connection: N(0, 1), clamped.
fn new_weight(rng: &mut Rng) -> i32 {
    ((normal(rng) * VAL_ONE as f64).round() as i32).clamp(-MAX_WEIGHT_Q, MAX_WEIGHT_Q)
}

/// Add a connection between a random source and a random hidden or output neuron that are not yet
/// connected. Returns false when the genome is at its cap or no free pair was found.
pub fn add_connection(g: &mut Genome, rng: &mut Rng, caps: &NetConfig) -> bool {
    if g.connections.len() >= caps.max_connections as usize {
        return false;
    }
    let nodes = g.nodes() as u64;
    let targets = (g.hidden + N_OUTPUTS) as u64;
    for _ in 0..32 {
        let from = rng.below(nodes) as u32;
        let to = (N_INPUTS as u64 + rng.below(targets)) as u32;
        if !g.connections.iter().any(|c| c.from == from && c.to == to) {
            g.connections.push(Connection { from, to, weight: new_weight(rng) });
            return true;
        }
    }
    false
}

/// Remove a random connection. Returns false if there is none.
pub fn remove_connection(g: &mut Genome, rng: &mut Rng) -> bool {
    if g.connections.is_empty() {
        return false;
    }
    let i = rng.below(g.connections.len() as u64) as usize;
    g.connections.remove(i);
    true
}

/// Split a random connection `a → b` (weight w) with a new hidden neuron h: `a → h` weight 1 and
/// `h → b` weight w, so the signal path is kept (through the squashing). The new neuron is the last
/// hidden one, so the outputs' node numbers move up by one.
pub fn add_neuron(g: &mut Genome, rng: &mut Rng, caps: &NetConfig) -> bool {
    if g.connections.is_empty()
        || g.hidden >= caps.max_hidden as usize
        || g.connections.len() >= caps.max_connections as usize
    {
        return false;
    }
    let i = rng.below(g.connections.len() as u64) as usize;
    let old_outputs = (N_INPUTS + g.hidden) as u32;
    let h = old_outputs; // the new hidden neuron takes the first output's old number
    for c in &mut g.connections {
        for n in [&mut c.from, &mut c.to] {
            if *n >= old_outputs {
                *n += 1;
            }
        }
    }
    g.hidden += 1;
    let split = g.connections.remove(i);
    g.connections.push(Connection { from: split.from, to: h, weight: VAL_ONE });
    g.connections.push(Connection { from: h, to: split.to, weight: split.weight });
    true
}

/// Remove a random hidden neuron with all its connections; later nodes move down by one.
pub fn remove_neuron(g: &mut Genome, rng: &mut Rng) -> bool {
    if g.hidden == 0 {
        return false;
    }
    let h = (N_INPUTS as u64 + rng.below(g.hidden as u64)) as u32;
    g.connections.retain(|c| c.from != h && c.to != h);
    for c in &mut g.connections {
        for n in [&mut c.from, &mut c.to] {
            if *n > h {
                *n -= 1;
            }
        }
    }
    g.hidden -= 1;
    true
}

/// Add `dw` (Q12) to the weight of `from → to`, making the connection if it is missing and the cap
/// allows; a missing connection with `dw` 0 is not made.
pub(super) fn add_weight(g: &mut Genome, from: u32, to: u32, dw: i32, caps: &NetConfig) {
    if let Some(c) = g.connections.iter_mut().find(|c| c.from == from && c.to == to) {
        c.weight = (c.weight + dw).clamp(-MAX_WEIGHT_Q, MAX_WEIGHT_Q);
    } else if dw != 0 && g.connections.len() < caps.max_connections as usize {
        g.connections.push(Connection { from, to, weight: dw.clamp(-MAX_WEIGHT_Q, MAX_WEIGHT_Q) });
    }
}

/// A sector-coherent mutation: a smooth profile over the 30 sectors, times an amplitude N(0, `sigma`),
/// added to the weights from every sector of one reading class to the left motor, and its mirror image
/// (sector s ↔ 29 − s) to the right motor; or, one time in six, the same amount added to both motors'
/// bias weights. The profile is a ramp across the field of view (with the mirror, a turn toward one
/// side: the shape of steering toward what is seen) or an inverted parabola over a random span of
/// sectors (1 to 15 either side of a random centre: a response to what is seen there). Why: point
/// mutations tune one of the 60 weights of a class at a time, and the networks they evolve read a few
/// sectors only (docs/REPRODUCTION.md); this operator changes the response to a class over the whole
/// field of view in one step, and a network built by it alone stays mirror-symmetric, as the robot is.
pub fn perturb_sectors(g: &mut Genome, rng: &mut Rng, sigma: f64, caps: &NetConfig) {
    let left = (N_INPUTS + g.hidden) as u32;
    let right = left + 1;
    let target = rng.below(CLASSES as u64 + 1) as usize;
    let profile = Profile::draw(rng);
    let amplitude = normal(rng) * sigma * VAL_ONE as f64;
    if target == CLASSES {
        let dw = amplitude.round() as i32;
        add_weight(g, BIAS as u32, left, dw, caps);
        add_weight(g, BIAS as u32, right, dw, caps);
        return;
    }
    for s in 0..SECTORS {
        let from = (target * SECTORS + s) as u32;
        add_weight(g, from, left, (amplitude * profile.at(s)).round() as i32, caps);
        add_weight(g, from, right, (amplitude * profile.at(SECTORS - 1 - s)).round() as i32, caps);
    }
}

/// The shape of a sector-coherent change over the 30 sectors: a ramp across the field of view, or an
/// inverted parabola over 1 to 15 sectors either side of a centre.
#[derive(Clone, Copy, Debug)]
pub struct Profile {
    ramp: bool,
    centre: f64,
    span: f64,
}

impl Profile {
    /// A random profile; draws, in order, ramp or bump, the centre and the span (both drawn either way).
    pub fn draw(rng: &mut Rng) -> Profile {
        let ramp = rng.chance(0.5);
        let (centre, span) = (rng.range(0.0, (SECTORS - 1) as f64), rng.range(1.0, 15.0));
        Profile { ramp, centre, span }
    }

    /// The profile at sector `s`, in [−1, 1] for a ramp and [0, 1] for a bump.
    pub fn at(&self, s: usize) -> f64 {
        let (s, last) = (s as f64, (SECTORS - 1) as f64);
        if self.ramp {
            (2.0 * s - last) / last
        } else {
            let x = (s - self.centre) / self.span;
            (1.0 - x * x).max(0.0)
        }
    }
}

/// One offspring: every operator applied with its probability, in a fixed order.
pub fn mutate(parent: &Genome, rng: &mut Rng, m: &MutationConfig, caps: &NetConfig) -> Genome {
    let mut g = parent.clone();
    perturb_weights(&mut g, rng, m.weight_rate, m.weight_sigma);
    if rng.chance(m.add_connection) {
        add_connection(&mut g, rng, caps);
    }
    if rng.chance(m.remove_connection) {
        remove_connection(&mut g, rng);
    }
    if rng.chance(m.add_neuron) {
        add_neuron(&mut g, rng, caps);
    }
    if rng.chance(m.remove_neuron) {
        remove_neuron(&mut g, rng);
    }
    // Drawn only when enabled, so runs without it keep their random streams (and results).
    if m.sector > 0.0 && rng.chance(m.sector) {
        perturb_sectors(&mut g, rng, m.sector_sigma, caps);
    }
    g
}

#[cfg(test)]
mod tests {
    use super::*;

    fn caps() -> NetConfig {
        NetConfig::default()
    }

    fn sample(seed: u64) -> Genome {
        let mut rng = Rng::new(seed, 1);
        Genome::random(&mut rng, 3, 30)
    }

    #[test]
    fn normal_has_unit_variance() {
        let mut rng = Rng::new(4, 4);
        let xs: Vec<f64> = (0..40_000).map(|_| normal(&mut rng)).collect();
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(mean.abs() < 0.02 && (var - 1.0).abs() < 0.03, "mean {mean} var {var}");
    }

    #[test]
    fn perturbation_changes_about_rate_of_the_weights_within_bounds() {
        let mut changed = 0;
        let mut total = 0;
        for seed in 0..200 {
            let g0 = sample(seed);
            let mut g = g0.clone();
            let mut rng = Rng::new(seed, 2);
            perturb_weights(&mut g, &mut rng, 0.1, 0.3);
            g.validate(&caps()).unwrap();
            assert_eq!(g.connections.len(), g0.connections.len());
            for (a, b) in g.connections.iter().zip(&g0.connections) {
                assert_eq!((a.from, a.to), (b.from, b.to));
                changed += (a.weight != b.weight) as usize;
                total += 1;
                assert!(a.weight.abs() <= MAX_WEIGHT_Q);
            }
        }
        let frac = changed as f64 / total as f64;
        assert!((0.08..0.12).contains(&frac), "{frac}");
        // clamping: a weight at the cap pushed by a huge sigma stays at the cap
        let mut g = Genome { hidden: 0, connections: vec![Connection { from: 0, to: 151, weight: MAX_WEIGHT_Q }] };
        let mut rng = Rng::new(1, 1);
        for _ in 0..50 {
            perturb_weights(&mut g, &mut rng, 1.0, 100.0);
            assert!(g.connections[0].weight.abs() <= MAX_WEIGHT_Q);
        }
    }

    #[test]
    fn add_and_remove_connection() {
        for seed in 0..100 {
            let mut g = sample(seed);
            let n = g.connections.len();
            let mut rng = Rng::new(seed, 3);
            assert!(add_connection(&mut g, &mut rng, &caps()));
            assert_eq!(g.connections.len(), n + 1);
            g.validate(&caps()).unwrap(); // also: no duplicate was added
            assert!(remove_connection(&mut g, &mut rng));
            assert_eq!(g.connections.len(), n);
            g.validate(&caps()).unwrap();
        }
        // at the cap nothing is added; with none, nothing is removed
        let tight = NetConfig { max_hidden: 256, max_connections: 30 };
        let mut g = sample(1);
        assert_eq!(g.connections.len(), 30);
        assert!(!add_connection(&mut g, &mut Rng::new(1, 1), &tight));
        let mut empty = Genome { hidden: 0, connections: vec![] };
        assert!(!remove_connection(&mut empty, &mut Rng::new(1, 1)));
    }

    #[test]
    fn add_neuron_splits_a_connection_and_renumbers_outputs() {
        for seed in 0..100 {
            let g0 = sample(seed);
            let mut g = g0.clone();
            let mut rng = Rng::new(seed, 5);
            assert!(add_neuron(&mut g, &mut rng, &caps()));
            g.validate(&caps()).unwrap();
            assert_eq!(g.hidden, g0.hidden + 1);
            assert_eq!(g.connections.len(), g0.connections.len() + 1);
            let h = (N_INPUTS + g0.hidden) as u32;
            let into: Vec<&Connection> = g.connections.iter().filter(|c| c.to == h).collect();
            let out: Vec<&Connection> = g.connections.iter().filter(|c| c.from == h).collect();
            assert_eq!((into.len(), out.len()), (1, 1));
            assert_eq!(into[0].weight, VAL_ONE);
            // the old connection a → b is gone and a → h → b carries its weight
            let renum = |n: u32| if n >= h { n + 1 } else { n };
            let old: Vec<(u32, u32, i32)> =
                g0.connections.iter().map(|c| (renum(c.from), renum(c.to), c.weight)).collect();
            let split = (into[0].from, out[0].to, out[0].weight);
            assert!(old.contains(&split));
            let mut rest: Vec<(u32, u32, i32)> =
                g.connections.iter().filter(|c| c.to != h && c.from != h).map(|c| (c.from, c.to, c.weight)).collect();
            rest.push(split);
            let mut old_sorted = old.clone();
            old_sorted.sort();
            rest.sort();
            assert_eq!(rest, old_sorted);
            // bias connections into the outputs follow the outputs' new numbers
            assert!(g.connections.iter().all(|c| c.from != BIAS as u32 || c.to >= N_INPUTS as u32));
        }
        let full = NetConfig { max_hidden: 3, max_connections: 2048 };
        assert!(!add_neuron(&mut sample(1), &mut Rng::new(1, 1), &full));
    }

    #[test]
    fn remove_neuron_drops_its_connections_and_renumbers() {
        for seed in 0..100 {
            let g0 = sample(seed);
            let mut g = g0.clone();
            let mut rng = Rng::new(seed, 6);
            assert!(remove_neuron(&mut g, &mut rng));
            g.validate(&caps()).unwrap();
            assert_eq!(g.hidden, g0.hidden - 1);
            // the connections that remain are the old ones not touching the removed neuron, renumbered
            let removed = (0..g0.hidden as u32).map(|i| N_INPUTS as u32 + i).find(|&h| {
                let keep: Vec<(u32, u32, i32)> = g0
                    .connections
                    .iter()
                    .filter(|c| c.from != h && c.to != h)
                    .map(|c| {
                        (if c.from > h { c.from - 1 } else { c.from }, if c.to > h { c.to - 1 } else { c.to }, c.weight)
                    })
                    .collect();
                keep == g.connections.iter().map(|c| (c.from, c.to, c.weight)).collect::<Vec<_>>()
            });
            assert!(removed.is_some(), "seed {seed}: result is not the parent minus one neuron");
        }
        let mut g = Genome { hidden: 0, connections: vec![] };
        assert!(!remove_neuron(&mut g, &mut Rng::new(1, 1)));
    }

    #[test]
    fn mutate_keeps_genomes_valid_over_many_generations() {
        let m =
            MutationConfig { add_neuron: 0.5, remove_neuron: 0.2, add_connection: 0.9, ..MutationConfig::default() };
        let caps = NetConfig { max_hidden: 8, max_connections: 60 };
        let mut g = Genome::random_default(3);
        let mut rng = Rng::new(9, 9);
        for _ in 0..3000 {
            g = mutate(&g, &mut rng, &m, &caps);
            g.validate(&caps).unwrap();
        }
        assert!(g.hidden <= 8 && g.connections.len() <= 60);
        // same seed, same offspring
        let a = mutate(&g, &mut Rng::new(5, 5), &m, &caps);
        let b = mutate(&g, &mut Rng::new(5, 5), &m, &caps);
        assert_eq!(a, b);
    }

    /// Is every weight from sector s of a class to the left motor equal to the one from sector 29 − s
    /// to the right motor, and the two bias weights equal?
    fn mirrored(g: &Genome) -> bool {
        let left = (N_INPUTS + g.hidden) as u32;
        let w = |from: u32, to: u32| g.connections.iter().find(|c| c.from == from && c.to == to).map(|c| c.weight);
        let mirror = |from: u32| if from == BIAS as u32 { from } else { from - from % 30 + 29 - from % 30 };
        g.connections.iter().all(|c| {
            let (from, to) = if c.to == left { (mirror(c.from), left + 1) } else { (mirror(c.from), left) };
            w(from, to) == Some(c.weight)
        })
    }

    #[test]
    fn sector_mutations_change_a_whole_class_and_keep_the_mirror() {
        let mut whole_class = 0;
        for seed in 0..200 {
            let mut rng = Rng::new(seed, 7);
            let mut g = Genome { hidden: 0, connections: vec![] };
            perturb_sectors(&mut g, &mut rng, 0.5, &caps());
            g.validate(&caps()).unwrap();
            assert!(mirrored(&g), "seed {seed}: one mutation broke the mirror: {g:?}");
            // one class (or the bias) only, both motors
            let classes: std::collections::BTreeSet<u32> = g.connections.iter().map(|c| c.from / 30).collect();
            assert!(classes.len() <= 1, "seed {seed}: {classes:?}");
            if g.connections.len() >= 2 * 10 {
                whole_class += 1;
            }
            for _ in 0..50 {
                perturb_sectors(&mut g, &mut rng, 0.5, &caps());
            }
            g.validate(&caps()).unwrap();
            assert!(mirrored(&g), "seed {seed}: 51 mutations broke the mirror");
        }
        // the ramps (half the class draws) touch all 30 sectors: many single mutations reach 10 or more
        assert!(whole_class > 50, "{whole_class} of 200 single mutations reached 10 sectors");
    }

    #[test]
    fn sector_mutations_respect_the_cap_and_only_run_when_enabled() {
        let tight = NetConfig { max_hidden: 0, max_connections: 25 };
        let mut g = Genome { hidden: 0, connections: vec![] };
        let mut rng = Rng::new(3, 3);
        for _ in 0..200 {
            perturb_sectors(&mut g, &mut rng, 0.5, &tight);
        }
        g.validate(&tight).unwrap();
        assert_eq!(g.connections.len(), 25);
        // with every other operator off, sector = 0 leaves a genome as it is and sector = 1 changes it
        let off = MutationConfig {
            weight_rate: 0.0,
            add_connection: 0.0,
            remove_connection: 0.0,
            add_neuron: 0.0,
            remove_neuron: 0.0,
            ..MutationConfig::default()
        };
        let on = MutationConfig { sector: 1.0, ..off.clone() };
        let g = sample(4);
        assert_eq!(mutate(&g, &mut Rng::new(1, 1), &off, &caps()), g);
        let changed = (0..20).filter(|&k| mutate(&g, &mut Rng::new(k, 1), &on, &caps()) != g).count();
        assert!(changed >= 18, "{changed} of 20");
    }
}
