//! The batch re-laid for the shaders: the lookup tables, connections four to a load, the cells as
//! 5 × 5 blocks in four quadrant tables, and the buffers' contents.

use super::*;

/// src/fixed.rs's tables as the shaders read them (layout.wgsl `dir`, `squash`): each direction's cosine
/// and sine in one word (low and high 16 bits; both are within ±2^14), so that a ray direction is one
/// gather, then the squash table; padded to whole 16-byte elements for the uniform binding (bound as
/// storage by the other layout).
pub(super) fn lookup_tables() -> Vec<i32> {
    let t = tables();
    let mut all: Vec<i32> = t.cos.iter().zip(&t.sin).map(|(&c, &s)| (c & 0xffff) | (s << 16)).collect();
    all.extend(&t.squash);
    all.resize(all.len().next_multiple_of(4), 0);
    all
}

/// The networks' connections as the shaders read them (shaders/net.wgsl): four to a 16-byte element,
/// each as one word `weight << 9 | source` (a source is below 2^9, 409 values at most; a weight within
/// ±2^15, MAX_WEIGHT 8 in Q12), and each neuron's run padded to whole elements with zero words (a zero
/// weight adds nothing to the sum: `(0 · v) >> 12 = 0`, and the sum of integers does not depend on the
/// order). Why: on llvmpipe every storage load is a loop over the SIMD lanes whatever its width, so four
/// connections a load cost about a quarter of one a load. [`genome_bytes`] is what a genome adds to the
/// bindings, for [`GpuBackend::split`]. `ranges` are each neuron's elements; the elements are
/// written straight into the upload (no copy of them in host memory: on a software
/// adapter that would be device memory twice).
pub(super) struct PackedConns<'a> {
    pub(super) nets: &'a crate::net::PackedNets,
    pub(super) ranges: Vec<[u32; 2]>,
    pub(super) elements: usize,
}

impl PackedConns<'_> {
    pub(super) fn of(nets: &crate::net::PackedNets) -> PackedConns<'_> {
        let mut ranges = Vec::with_capacity(nets.neurons.len());
        let mut at = 0u32;
        for &[a, b] in &nets.neurons {
            let first = at;
            at += (b - a).div_ceil(4);
            ranges.push([first, at]);
        }
        PackedConns { nets, ranges, elements: at as usize }
    }

    /// The elements' words, in order.
    pub(super) fn words(&self) -> impl Iterator<Item = i32> + '_ {
        self.nets.neurons.iter().flat_map(move |&[a, b]| {
            let conns = &self.nets.conns[a as usize..b as usize];
            (0..conns.len().next_multiple_of(4)).map(move |k| {
                conns.get(k).map_or(0, |c| {
                    debug_assert!(c.src < 512 && c.weight.abs() <= 1 << 15);
                    (c.weight << 9) | c.src as i32
                })
            })
        })
    }
}

/// Bytes genome `idx` adds to the step's bindings: its header (16), its neurons' ranges (8 each) and its
/// packed connections (16 for each started four, per neuron, as [`PackedConns`] lays them out). The split
/// keeps the sum within one binding, which keeps each of the three arrays within it.
pub(super) fn genome_bytes(nets: &crate::net::PackedNets, idx: u32) -> u64 {
    let h = nets.headers[idx as usize];
    let neurons = &nets.neurons[h.neuron_offset as usize..][..h.hidden as usize + crate::net::N_OUTPUTS];
    16 + 8 * neurons.len() as u64 + neurons.iter().map(|&[a, b]| 16 * (b - a).div_ceil(4) as u64).sum::<u64>()
}

/// What a binding of the batch is filled with: bytes as they are, or the packed connections.
pub(super) enum Contents<'a> {
    Bytes(&'a [u8]),
    Conns(&'a PackedConns<'a>),
}

impl Contents<'_> {
    pub(super) fn len(&self) -> usize {
        match self {
            Contents::Bytes(b) => b.len(),
            Contents::Conns(c) => 16 * c.elements,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_packed_directions_unpack_to_the_cpu_tables() {
        let (t, all) = (tables(), lookup_tables());
        assert_eq!(all.len() % 4, 0);
        for (k, &w) in all.iter().enumerate().take(t.cos.len()) {
            // layout.wgsl `dir`: the low half sign-extended, the high half by an arithmetic shift
            assert_eq!(((w << 16) >> 16, w >> 16), (t.cos[k], t.sin[k]), "direction {k}");
        }
        assert_eq!(&all[t.cos.len()..t.cos.len() + t.squash.len()], &t.squash[..]);
    }

    #[test]
    fn the_packed_connections_unpack_to_each_neurons_own() {
        let mut rng = crate::rng::Rng::new(7, 0);
        let mut nets = crate::net::PackedNets::default();
        for (hidden, conns) in [(0, 1), (2, 50), (5, 7), (30, 400)] {
            nets.push(&crate::net::Genome::random(&mut rng, hidden, conns));
        }
        let packed = PackedConns::of(&nets);
        // what the split counts is what the three bindings hold
        let counted: u64 = (0..nets.headers.len() as u32).map(|x| genome_bytes(&nets, x)).sum();
        assert_eq!(counted, (16 * nets.headers.len() + 8 * packed.ranges.len() + 16 * packed.elements) as u64);
        let words: Vec<i32> = packed.words().collect();
        assert_eq!(words.len(), 4 * packed.elements);
        assert_eq!(Contents::Conns(&packed).len(), 16 * packed.elements);
        assert_eq!(packed.ranges.len(), nets.neurons.len());
        for (&[a, b], &[p, q]) in nets.neurons.iter().zip(&packed.ranges) {
            let words = &words[4 * p as usize..4 * q as usize];
            let n = (b - a) as usize;
            // whole elements, no more than needed; the padding zero words
            assert_eq!(words.len(), n.div_ceil(4) * 4);
            assert!(words[n..].iter().all(|&w| w == 0));
            // shaders/net.wgsl: source in the low 9 bits, weight by an arithmetic shift
            let unpacked: Vec<(u32, i32)> = words[..n].iter().map(|&w| ((w & 511) as u32, w >> 9)).collect();
            let want: Vec<(u32, i32)> = nets.conns[a as usize..b as usize].iter().map(|c| (c.src, c.weight)).collect();
            assert_eq!(unpacked, want);
        }
        // extreme weights and the last source survive
        let mut g = crate::net::Genome::random(&mut rng, 0, 0);
        g.connections = vec![
            crate::net::Connection { from: 150, to: 151, weight: -crate::net::MAX_WEIGHT_Q },
            crate::net::Connection { from: 152, to: 152, weight: crate::net::MAX_WEIGHT_Q },
        ];
        let mut one = crate::net::PackedNets::default();
        one.push(&g);
        let w: Vec<(u32, i32)> =
            PackedConns::of(&one).words().filter(|&w| w != 0).map(|w| ((w & 511) as u32, w >> 9)).collect();
        assert_eq!(w, [(150, -crate::net::MAX_WEIGHT_Q), (152, crate::net::MAX_WEIGHT_Q)]);
    }

    #[test]
    fn the_eight_worlds_of_a_run_fit_the_uniform_layout() {
        let batch = crate::blocks::eight_worlds_batch();
        assert!(block_words(&batch) <= UNIFORM_BLOCKS, "{} blocks", block_words(&batch));
    }
}
