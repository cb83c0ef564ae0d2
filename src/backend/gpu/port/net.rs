//! shaders/net.wgsl on the CPU: `eval_net` for one robot.

use super::fixed::squash;
use super::layout::{val_at, Vals};
use crate::fixed::VAL_SHIFT;
use crate::layout::{NEURONS_AT, SOURCE_BITS};

/// shaders/net.wgsl `eval_net` for one robot: `words` the step's array of worlds and networks
/// (src/backend/gpu/pack.rs `WorldsAndNets`: connections four to an element), `nets_at` its first
/// genome's element, `vals` in the shaders' layout (readings two to a word, then the bias, hidden and
/// output neurons), `lookup` the shaders' lookup table. Returns (left, right, saturated).
pub fn eval_packed(words: &[i32], nets_at: u32, idx: u32, vals: &mut Vals, lookup: &[i32]) -> (i32, i32, bool) {
    let elem = |e: i32| &words[4 * e as usize..4 * e as usize + 4];
    let neurons_at = NEURONS_AT as usize;
    let h = elem((nets_at + idx) as i32);
    let hidden = h[1] as usize;
    let mut sat = false;
    for n in 0..hidden + 2 {
        let range = elem(h[0] + n as i32);
        let mut sum = 0i32;
        for q in &words[4 * range[0] as usize..4 * range[1] as usize] {
            sum += ((q >> SOURCE_BITS) * val_at(vals, (*q as u32) & ((1 << SOURCE_BITS) - 1))) >> VAL_SHIFT;
        }
        vals[neurons_at + n] = if n < hidden {
            squash(sum, lookup)
        } else {
            sat |= sum.abs() > 4096;
            sum.clamp(-4096, 4096)
        };
    }
    (vals[neurons_at + hidden], vals[neurons_at + hidden + 1], sat)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::gpu::pack::{lookup_tables, WorldsAndNets};
    use crate::fixed::tables;
    use crate::layout::{N_READINGS, PACKED_READINGS};
    use crate::rng::Rng;

    #[test]
    fn the_packed_network_gives_the_reference_networks_values_step_after_step() {
        use crate::net::{Genome, PackedNets, N_INPUTS};
        let mut rng = Rng::new(11, 0x4e455453);
        let mut nets = PackedNets::default();
        // from two connections to the caps (256 hidden neurons, 2048 connections), recurrent loops included
        let sizes = [(0, 2), (2, 20), (4, 50), (16, 300), (64, 1000), (256, 2048), (256, 600), (1, 2048)];
        let mut genomes: Vec<Genome> = sizes.iter().map(|&(h, c)| Genome::random(&mut rng, h, c)).collect();
        // the role input (after the outputs) read by each genome with room for one more connection
        for g in genomes.iter_mut().filter(|g| g.connections.len() < 2048) {
            let to = (N_INPUTS + g.hidden) as u32;
            g.connections.push(crate::net::Connection { from: g.role(), to, weight: -3000 });
        }
        for g in &genomes {
            nets.push(g);
        }
        assert!(nets.conns.len() >= 2048 + 2048, "the caps are reached");
        let none = crate::oracle::Fields::default();
        let packed = WorldsAndNets::of(&[], &nets, &none);
        let words: Vec<i32> = packed.words().collect();
        let lookup = lookup_tables();
        let squash_table = &tables().squash;
        for (i, g) in genomes.iter().enumerate() {
            let mut reference = vec![0i32; N_INPUTS + g.hidden + 3];
            let mut shader = [0i32; crate::layout::PACKED_VALUES as usize];
            for step in 0..20 {
                let readings: Vec<i32> = (0..150).map(|_| rng.below(4097) as i32).collect();
                reference[..150].copy_from_slice(&readings);
                reference[150] = 4096;
                for p in 0..PACKED_READINGS as usize {
                    shader[p] = readings[2 * p] | (readings[2 * p + 1] << 16);
                }
                shader[N_READINGS as usize - PACKED_READINGS as usize] = 4096;
                let role = crate::net::role_value(step % 3, 3);
                reference[N_INPUTS + g.hidden + 2] = role;
                shader[(N_INPUTS - PACKED_READINGS as usize) + g.hidden + 2] = role;
                let want = crate::net::eval(&nets, i as u32, &mut reference, squash_table);
                let got = eval_packed(&words, packed.nets_at(), i as u32, &mut shader, &lookup);
                assert_eq!(got, want, "genome {i} ({sizes:?}), step {step}", sizes = sizes[i]);
                let neurons_at = (N_INPUTS as u32 - PACKED_READINGS) as usize;
                assert_eq!(
                    &shader[neurons_at..neurons_at + g.hidden + 2],
                    &reference[N_INPUTS..N_INPUTS + g.hidden + 2],
                    "genome {i}, step {step}"
                );
            }
        }
    }
}
