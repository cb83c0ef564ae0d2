//! The batch re-laid for the shaders: the lookup tables, the worlds and networks in one array
//! (connections four to a load), and the buffers' contents. (The cells as 5 × 5 blocks in four
//! quadrant tables: src/blocks.rs.)

use crate::fixed::tables;
use crate::layout::{WorldHeader, SOURCE_BITS};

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

/// The step's one read-only array of the batch's worlds and networks (binding 1 of shaders/layout.wgsl,
/// elements of four words): the world headers of the cell blocks (`width, height, cell_offset,
/// stride`), then from [`WorldsAndNets::nets_at`] one element per genome (`first neuron, hidden`), one per
/// neuron (`first connection, end`, all element indices into this array), and the connections, four to
/// an element, each as one word `weight << 9 | source` (a source is below 2^9, 410 values at most; a
/// weight within ±2^15, MAX_WEIGHT 8 in Q12), each neuron's run padded to whole elements with zero
/// words (a zero weight adds nothing to the sum: `(0 · v) >> 12 = 0`, and the sum of integers does not
/// depend on the order), then from [`WorldsAndNets::fields_at`] one element per distance field of the
/// oracle (`first element, row stride`) and the fields' words, four to an element, each field padded to
/// whole elements (src/oracle.rs). Why one array: WebGPU's default limit is 8 storage buffers per shader stage,
/// and the worlds, genomes, neurons and connections are all read-only and read alike. Why four
/// connections a load: on llvmpipe every storage load is a loop over the SIMD lanes whatever its width,
/// so four a load cost about a quarter of one a load. [`genome_bytes`] is what a genome adds, for
/// [`GpuBackend::split`]. The words are written straight into the upload (no copy in host memory: on
/// a software adapter that would be device memory twice).
pub(super) struct WorldsAndNets<'a> {
    pub(super) worlds: &'a [WorldHeader],
    pub(super) nets: &'a crate::net::PackedNets,
    pub(super) fields: &'a crate::oracle::Fields,
    /// Each neuron's connections, `[first, end)` in elements from the first connection's.
    pub(super) ranges: Vec<[u32; 2]>,
    /// Elements of connections.
    pub(super) elements: usize,
}

impl WorldsAndNets<'_> {
    pub(super) fn of<'a>(
        worlds: &'a [WorldHeader],
        nets: &'a crate::net::PackedNets,
        fields: &'a crate::oracle::Fields,
    ) -> WorldsAndNets<'a> {
        let mut ranges = Vec::with_capacity(nets.neurons.len());
        let mut at = 0u32;
        for &[a, b] in &nets.neurons {
            let first = at;
            at += (b - a).div_ceil(4);
            ranges.push([first, at]);
        }
        WorldsAndNets { worlds, nets, fields, ranges, elements: at as usize }
    }

    /// The element of the first genome's header.
    pub(super) fn nets_at(&self) -> u32 {
        self.worlds.len() as u32
    }

    /// The element of the first neuron's range.
    fn neurons_at(&self) -> u32 {
        self.nets_at() + self.nets.headers.len() as u32
    }

    /// The element of the first connections.
    pub(super) fn conns_at(&self) -> u32 {
        self.neurons_at() + self.ranges.len() as u32
    }

    /// The element of the first distance field's header.
    pub(super) fn fields_at(&self) -> u32 {
        self.conns_at() + self.elements as u32
    }

    /// Each field's words, in order.
    fn field_words(&self) -> impl Iterator<Item = &[u32]> + '_ {
        (0..self.fields.heads.len() as u32).map(|f| self.fields.field(f).0)
    }

    /// Elements in all.
    pub(super) fn len(&self) -> usize {
        let data: usize = self.field_words().map(|w| w.len().div_ceil(4)).sum();
        self.fields_at() as usize + self.fields.heads.len() + data
    }

    /// The words, in order.
    pub(super) fn words(&self) -> impl Iterator<Item = i32> + '_ {
        let worlds = self.worlds.iter().flat_map(|w| [w.width, w.height, w.cell_offset, w.stride].map(|v| v as i32));
        let neurons_at = self.neurons_at();
        let headers =
            self.nets.headers.iter().flat_map(move |h| [(neurons_at + h.neuron_offset) as i32, h.hidden as i32, 0, 0]);
        let conns_at = self.conns_at();
        let ranges = self.ranges.iter().flat_map(move |&[a, b]| [(conns_at + a) as i32, (conns_at + b) as i32, 0, 0]);
        let conns = self.nets.neurons.iter().flat_map(move |&[a, b]| {
            let conns = &self.nets.conns[a as usize..b as usize];
            (0..conns.len().next_multiple_of(4)).map(move |k| {
                conns.get(k).map_or(0, |c| {
                    debug_assert!(c.src < 512 && c.weight.abs() <= 1 << 15);
                    (c.weight << SOURCE_BITS) | c.src as i32
                })
            })
        });
        let mut first = self.fields_at() + self.fields.heads.len() as u32;
        let field_heads: Vec<i32> = self
            .field_words()
            .zip(&self.fields.heads)
            .flat_map(|(w, h)| {
                let at = first;
                first += w.len().div_ceil(4) as u32;
                [at as i32, h[1] as i32, 0, 0]
            })
            .collect();
        let field_data = self
            .field_words()
            .flat_map(|w| (0..w.len().next_multiple_of(4)).map(move |k| w.get(k).map_or(0, |&d| d as i32)));
        worlds.chain(headers).chain(ranges).chain(conns).chain(field_heads).chain(field_data)
    }
}

/// Bytes genome `idx` adds to the step's read-only array ([`WorldsAndNets`]): its header (16), its
/// neurons' ranges (16 each) and its packed connections (16 for each started four, per neuron).
pub(super) fn genome_bytes(nets: &crate::net::PackedNets, idx: u32) -> u64 {
    let h = nets.headers[idx as usize];
    let neurons = &nets.neurons[h.neuron_offset as usize..][..h.hidden as usize + crate::net::N_OUTPUTS];
    16 + 16 * neurons.len() as u64 + neurons.iter().map(|&[a, b]| 16 * (b - a).div_ceil(4) as u64).sum::<u64>()
}

/// Bytes distance field `f` adds to the step's read-only array: its header and its words.
pub(super) fn field_bytes(fields: &crate::oracle::Fields, f: u32) -> u64 {
    16 + 16 * fields.field(f).0.len().div_ceil(4) as u64
}

/// What a binding of the batch is filled with: bytes as they are, the worlds and networks, or nothing
/// (this many bytes, as wgpu creates them: zero).
pub(super) enum Contents<'a> {
    Bytes(&'a [u8]),
    WorldsAndNets(&'a WorldsAndNets<'a>),
    Zeroed(usize),
}

impl Contents<'_> {
    pub(super) fn len(&self) -> usize {
        match self {
            Contents::Bytes(b) => b.len(),
            Contents::WorldsAndNets(w) => 16 * w.len(),
            Contents::Zeroed(n) => *n,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::gpu::UNIFORM_BLOCKS;
    use crate::blocks::block_words;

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
    fn the_worlds_and_nets_array_unpacks_to_the_batchs_own() {
        let mut rng = crate::rng::Rng::new(7, 0);
        let mut nets = crate::net::PackedNets::default();
        for (hidden, conns) in [(0, 1), (2, 50), (5, 7), (30, 400)] {
            nets.push(&crate::net::Genome::random(&mut rng, hidden, conns));
        }
        let batch = crate::blocks::eight_worlds_batch();
        let worlds: Vec<WorldHeader> = crate::blocks::cell_blocks(&batch).0;
        // three distance fields of two worlds (of 5 + 1 words, 0 + 1 padding: the element boundaries)
        let mut fields = crate::oracle::Fields::default();
        for (w, goal) in [(0u32, (3 << 16, 2 << 16)), (5, (7 << 16, 9 << 16)), (0, (5 << 16, 5 << 16))] {
            fields.field_for(&batch.params, w, &batch.worlds[w as usize], &batch.cells, goal, (1 << 16, 1 << 16));
        }
        let packed = WorldsAndNets::of(&worlds, &nets, &fields);
        let words: Vec<i32> = packed.words().collect();
        assert_eq!(words.len(), 4 * packed.len());
        assert_eq!(Contents::WorldsAndNets(&packed).len(), 16 * packed.len());
        // what the split counts is what the genomes and fields add to the array
        let counted: u64 = (0..nets.headers.len() as u32).map(|x| genome_bytes(&nets, x)).sum::<u64>()
            + (0..3).map(|f| field_bytes(&fields, f)).sum::<u64>();
        assert_eq!(counted + 16 * worlds.len() as u64, 16 * packed.len() as u64);
        let elem = |e: i32| &words[4 * e as usize..4 * e as usize + 4];
        // shaders/layout.wgsl `world`
        for (i, w) in worlds.iter().enumerate() {
            assert_eq!(elem(i as i32), [w.width, w.height, w.cell_offset, w.stride].map(|v| v as i32));
        }
        for (idx, h) in nets.headers.iter().enumerate() {
            // shaders/net.wgsl `eval_net`: the header, each neuron's range, its connections
            let head = elem((packed.nets_at() + idx as u32) as i32);
            assert_eq!(head[1], h.hidden as i32);
            for n in 0..h.hidden as usize + crate::net::N_OUTPUTS {
                let [a, b] = nets.neurons[h.neuron_offset as usize + n];
                let range = elem(head[0] + n as i32);
                let got = &words[4 * range[0] as usize..4 * range[1] as usize];
                let k = (b - a) as usize;
                // whole elements, no more than needed; the padding zero words
                assert_eq!(got.len(), k.div_ceil(4) * 4);
                assert!(got[k..].iter().all(|&w| w == 0));
                // source in the low 9 bits, weight by an arithmetic shift
                let unpacked: Vec<(u32, i32)> = got[..k].iter().map(|&w| ((w & 511) as u32, w >> 9)).collect();
                let want: Vec<(u32, i32)> =
                    nets.conns[a as usize..b as usize].iter().map(|c| (c.src, c.weight)).collect();
                assert_eq!(unpacked, want, "genome {idx}, neuron {n}");
            }
        }
        // shaders/control.wgsl `oracle`: each field's header, then its words from the element it names
        for f in 0..3u32 {
            let head = elem((packed.fields_at() + f) as i32);
            let (want, stride) = fields.field(f);
            assert_eq!(head[1], stride as i32);
            let got = &words[4 * head[0] as usize..][..want.len()];
            assert!(got.iter().zip(want).all(|(&g, &w)| g as u32 == w), "field {f}");
        }
        // extreme weights and the last source survive
        let mut g = crate::net::Genome::random(&mut rng, 0, 0);
        g.connections = vec![
            crate::net::Connection { from: 150, to: 151, weight: -crate::net::MAX_WEIGHT_Q },
            crate::net::Connection { from: 152, to: 152, weight: crate::net::MAX_WEIGHT_Q },
        ];
        let mut one = crate::net::PackedNets::default();
        one.push(&g);
        let none = crate::oracle::Fields::default();
        let packed = WorldsAndNets::of(&[], &one, &none);
        let w: Vec<(u32, i32)> = packed
            .words()
            .skip(4 * packed.conns_at() as usize)
            .filter(|&w| w != 0)
            .map(|w| ((w & 511) as u32, w >> 9))
            .collect();
        assert_eq!(w, [(150, -crate::net::MAX_WEIGHT_Q), (152, crate::net::MAX_WEIGHT_Q)]);
    }

    #[test]
    fn the_eight_worlds_of_a_run_fit_the_uniform_layout() {
        let batch = crate::blocks::eight_worlds_batch();
        assert!(block_words(&batch) <= UNIFORM_BLOCKS, "{} blocks", block_words(&batch));
    }
}
