//! Hidden neurons in mirrored pairs, the coevolution network kinds beyond linear sector maps
//! (`coevolution.network`). The robot is mirror-symmetric (sector s of a class sees what sector
//! 29 − s sees in the mirrored world; the left wheel mirrors the right), and the sector-coherent
//! mutation keeps its networks so; these operators keep that symmetry with hidden neurons too: hidden
//! neurons come in pairs (2j, 2j + 1), each the mirror image of the other, and every weight change is
//! made to a connection and to its mirror image at once.
//!
//! A pair's input weights are a sector-coherent filter (a ramp or a bump over the 30 sectors of one
//! reading class, as [`super::mutate::perturb_sectors`] draws them), so a neuron responds to a class
//! over the whole field of view in one mutation. Under [`NetworkKind::Recurrent`] each neuron of a
//! pair also feeds itself (a leaky memory: a goal or wall seen a while ago still drives the wheels);
//! no hidden neuron feeds another, since neurons update in index order (src/net.rs) and a connection
//! between the two of a pair would read one's new value and the other's old one, breaking the mirror.

use super::mutate::{add_weight, normal, Profile};
use crate::config::{NetConfig, NetworkKind};
use crate::fixed::VAL_ONE;
use crate::net::{Genome, BIAS, N_INPUTS, N_OUTPUTS};
use crate::rng::Rng;
use crate::sense::{CLASSES, SECTORS};

/// The mirror image of node `n` of a genome with `hidden` hidden neurons: reading sector s of a class
/// ↔ sector 29 − s of it, hidden neuron 2j ↔ 2j + 1, left motor ↔ right motor; the bias and the role
/// input are their own.
pub fn mirror(n: u32, hidden: usize) -> u32 {
    let n = n as usize;
    let (inputs, outputs) = (CLASSES * SECTORS, N_INPUTS + hidden);
    let m = if n < inputs {
        (n / SECTORS) * SECTORS + (SECTORS - 1 - n % SECTORS)
    } else if n < N_INPUTS || n >= outputs + N_OUTPUTS {
        n // the bias, the role input
    } else if n < outputs {
        N_INPUTS + ((n - N_INPUTS) ^ 1)
    } else {
        outputs + ((n - outputs) ^ 1)
    };
    m as u32
}

/// Whether the genome is its own mirror image: an even number of hidden neurons, every connection's
/// mirror image present with the same weight, and each connection from the role input present to the
/// mirror image of its target too (with any weight: [`perturb_role`] makes both the symmetric and the
/// antisymmetric parts).
pub fn is_mirrored(g: &Genome) -> bool {
    let m = |n| mirror(n, g.hidden);
    let role = g.role();
    g.hidden.is_multiple_of(2)
        && g.connections.iter().all(|c| {
            g.connections
                .iter()
                .any(|d| d.from == m(c.from) && d.to == m(c.to) && (c.from == role || d.weight == c.weight))
        })
}

/// Add `dw` (Q12) to `from → to` and to its mirror image ([`add_weight`] each); nothing changes when the
/// cap leaves no room for both.
fn add_mirrored(g: &mut Genome, from: u32, to: u32, dw: i32, caps: &NetConfig) {
    let image = (mirror(from, g.hidden), mirror(to, g.hidden), dw);
    add_both(g, [(from, to, dw), image], caps);
}

/// Add each `(from, to, dw)` of the pair ([`add_weight`]), both or, when the first `dw` is 0 or the cap
/// leaves no room for both connections, neither.
fn add_both(g: &mut Genome, pair: [(u32, u32, i32); 2], caps: &NetConfig) {
    let missing = pair.iter().filter(|&&(f, t, _)| !g.connections.iter().any(|c| c.from == f && c.to == t)).count();
    if pair[0].2 == 0 || g.connections.len() + missing > caps.max_connections as usize {
        return;
    }
    for (f, t, dw) in pair {
        add_weight(g, f, t, dw, caps);
    }
}

/// A role mutation: N(0, `sigma`) added to the weights from the role input to one mirrored pair of
/// targets (the motors, or a hidden pair, drawn evenly), to both with the same sign (half the time:
/// ranks differ in speed, or in how strongly a pair's filter drives them) or with opposite signs (ranks
/// turn to opposite sides; the team is then its own mirror image with the ranks reversed, as the role
/// values are). Nothing changes when the cap leaves no room for both connections.
pub fn perturb_role(g: &mut Genome, rng: &mut Rng, sigma: f64, caps: &NetConfig) {
    let pairs = g.hidden / 2;
    let pick = rng.below(pairs as u64 + 1) as usize;
    let first = (N_INPUTS + if pick == pairs { g.hidden } else { 2 * pick }) as u32;
    let opposite = rng.below(2) == 1;
    let dw = draw(rng, sigma);
    let role = g.role();
    add_both(g, [(role, first, dw), (role, first + 1, if opposite { -dw } else { dw })], caps);
}

/// A Q12 weight of N(0, `sigma`).
fn draw(rng: &mut Rng, sigma: f64) -> i32 {
    (normal(rng) * sigma * VAL_ONE as f64).round() as i32
}

/// Add a sector-coherent filter of one reading class (amplitude N(0, `sigma`)) to the inputs of the
/// pair's first neuron `h` (its mirror gets the mirrored filter).
fn add_filter(g: &mut Genome, rng: &mut Rng, h: u32, sigma: f64, caps: &NetConfig) {
    let class = rng.below(CLASSES as u64) as usize;
    let profile = Profile::draw(rng);
    let amplitude = normal(rng) * sigma * VAL_ONE as f64;
    for s in 0..SECTORS {
        add_mirrored(g, (class * SECTORS + s) as u32, h, (amplitude * profile.at(s)).round() as i32, caps);
    }
}

/// A new mirrored pair of hidden neurons (the outputs' numbers move up by two): a sector-coherent filter
/// and a bias on their inputs, small weights N(0, `sigma`) to both motors, and under the recurrent kind
/// a self-connection of weight uniform in [0, 1). Returns false when the caps leave no room.
pub fn add_pair(g: &mut Genome, rng: &mut Rng, sigma: f64, kind: NetworkKind, caps: &NetConfig) -> bool {
    // 30 filter connections, a bias, two motors and a self-loop, each mirrored
    if g.hidden + 2 > caps.max_hidden as usize
        || g.connections.len() + 2 * (SECTORS + 4) > caps.max_connections as usize
    {
        return false;
    }
    let old_outputs = (N_INPUTS + g.hidden) as u32;
    for c in &mut g.connections {
        for n in [&mut c.from, &mut c.to] {
            if *n >= old_outputs {
                *n += 2;
            }
        }
    }
    g.hidden += 2;
    let h = old_outputs;
    let (left, right) = (h + 2, h + 3);
    add_filter(g, rng, h, sigma, caps);
    let bias = draw(rng, sigma);
    add_mirrored(g, BIAS as u32, h, bias, caps);
    for motor in [left, right] {
        let w = draw(rng, sigma);
        add_mirrored(g, h, motor, w, caps);
    }
    if kind == NetworkKind::Recurrent {
        let w = (rng.unit() * VAL_ONE as f64).round() as i32;
        add_mirrored(g, h, h, w, caps);
    }
    true
}

/// Change one existing pair: a sector-coherent filter added to its inputs (half the time), its weights
/// to the motors (a quarter), or its bias and, under the recurrent kind, its self-connection (a
/// quarter), each by N(0, `sigma`) and mirrored. Returns false when there is no pair.
pub fn perturb_pair(g: &mut Genome, rng: &mut Rng, sigma: f64, kind: NetworkKind, caps: &NetConfig) -> bool {
    let pairs = g.hidden / 2;
    if pairs == 0 {
        return false;
    }
    let h = (N_INPUTS + 2 * rng.below(pairs as u64) as usize) as u32;
    let outputs = (N_INPUTS + g.hidden) as u32;
    match rng.below(4) {
        0 | 1 => add_filter(g, rng, h, sigma, caps),
        2 => {
            for motor in [outputs, outputs + 1] {
                let w = draw(rng, sigma);
                add_mirrored(g, h, motor, w, caps);
            }
        }
        _ => {
            let w = draw(rng, sigma);
            add_mirrored(g, BIAS as u32, h, w, caps);
            if kind == NetworkKind::Recurrent {
                let w = draw(rng, sigma);
                add_mirrored(g, h, h, w, caps);
            }
        }
    }
    true
}

/// One hidden-neuron mutation: a new pair when there is none, else a new pair one time in four (when
/// the caps allow) and a change to an existing pair otherwise.
pub fn perturb_hidden(g: &mut Genome, rng: &mut Rng, sigma: f64, kind: NetworkKind, caps: &NetConfig) {
    let grow = g.hidden < 2 || rng.chance(0.25);
    if !(grow && add_pair(g, rng, sigma, kind, caps)) {
        perturb_pair(g, rng, sigma, kind, caps);
    }
}

// the mirror pairs the two motors
const _: () = assert!(N_OUTPUTS == 2);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::evolve::mutate::perturb_sectors;

    #[test]
    fn mirror_is_an_involution_that_swaps_sides() {
        for hidden in [0, 2, 6] {
            let nodes = (N_INPUTS + hidden + N_OUTPUTS) as u32;
            for n in 0..nodes {
                let m = mirror(n, hidden);
                assert!(m < nodes && mirror(m, hidden) == n, "{n} {m}");
                assert_eq!(m == n, n == BIAS as u32, "only the bias is its own image: {n}");
            }
        }
        assert_eq!(mirror(0, 0), 29); // wall, leftmost sector ↔ rightmost
        assert_eq!(mirror(N_INPUTS as u32, 0), N_INPUTS as u32 + 1); // the motors
    }

    #[test]
    fn pairs_keep_networks_mirrored_valid_and_within_caps() {
        let caps = NetConfig::default();
        for kind in [NetworkKind::Hidden, NetworkKind::Recurrent] {
            for seed in 0..40 {
                let mut rng = Rng::new(seed, 9);
                let mut g = Genome { hidden: 0, connections: Vec::new() };
                for i in 0..30 {
                    if i % 3 == 0 {
                        perturb_sectors(&mut g, &mut rng, 0.5, &caps);
                    } else {
                        perturb_hidden(&mut g, &mut rng, 0.5, kind, &caps);
                    }
                    g.validate(&caps).unwrap();
                    assert!(is_mirrored(&g), "seed {seed} step {i}: {:?}", g.connections);
                }
                assert!(g.hidden >= 2 && g.hidden.is_multiple_of(2));
                let self_loops = g.connections.iter().filter(|c| c.from == c.to).count();
                assert_eq!(self_loops > 0, kind == NetworkKind::Recurrent, "seed {seed}");
                // no hidden neuron feeds another: the mirror survives the in-order update
                let hidden = N_INPUTS as u32..(N_INPUTS + g.hidden) as u32;
                assert!(g
                    .connections
                    .iter()
                    .all(|c| !(hidden.contains(&c.from) && hidden.contains(&c.to) && c.from != c.to)));
            }
        }
        // tight caps: no pair is added and nothing half-mirrored is left
        let tight = NetConfig { max_hidden: 1, max_connections: 2048 };
        let mut g = Genome { hidden: 0, connections: Vec::new() };
        let mut rng = Rng::new(1, 1);
        assert!(!add_pair(&mut g, &mut rng, 0.5, NetworkKind::Hidden, &tight));
        perturb_hidden(&mut g, &mut rng, 0.5, NetworkKind::Hidden, &tight);
        assert_eq!((g.hidden, g.connections.len()), (0, 0));
        let few = NetConfig { max_hidden: 256, max_connections: 70 };
        for _ in 0..20 {
            perturb_hidden(&mut g, &mut rng, 0.5, NetworkKind::Recurrent, &few);
            g.validate(&few).unwrap();
            assert!(is_mirrored(&g));
        }
    }

    #[test]
    fn a_mirrored_network_turns_the_mirrored_way() {
        // one recurrent pair and direct weights; readings mirrored give wheel commands swapped
        let caps = NetConfig::default();
        let mut rng = Rng::new(5, 5);
        let mut g = Genome { hidden: 0, connections: Vec::new() };
        for _ in 0..6 {
            perturb_hidden(&mut g, &mut rng, 1.0, NetworkKind::Recurrent, &caps);
            perturb_sectors(&mut g, &mut rng, 1.0, &caps);
        }
        let mut nets = crate::net::PackedNets::default();
        nets.push(&g);
        let t = crate::fixed::tables();
        let mut seen = [[0i32; crate::net::NET_VALUES]; 2];
        for step in 0..5 {
            for (side, vals) in seen.iter_mut().enumerate() {
                for (n, v) in vals[..CLASSES * SECTORS].iter_mut().enumerate() {
                    let src = if side == 0 { n } else { mirror(n as u32, 0) as usize };
                    *v = ((src * 37 + step * 11) % 17) as i32 * 240;
                }
                vals[BIAS] = VAL_ONE;
            }
            let (l0, r0, _) = crate::net::eval(&nets, 0, &mut seen[0], &t.squash);
            let (l1, r1, _) = crate::net::eval(&nets, 0, &mut seen[1], &t.squash);
            assert_eq!((l0, r0), (r1, l1), "step {step}");
        }
    }
}
