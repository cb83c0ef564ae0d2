//! Genomes of arbitrarily connected networks (docs/DESIGN.md, "Networks"), their JSON files, packing into CSR arrays, and
//! the integer evaluation that every backend performs.
//!
//! Nodes are numbered `0..151` inputs (`0..150` readings, [`BIAS`] = 150 the bias input, always 1.0),
//! then `151..151+H` hidden neurons, then the left and right motor outputs. Connections go from any node
//! to a hidden or output neuron; recurrent and self loops are allowed. One more source follows the
//! outputs, the role input ([`Genome::role`], [`role_value`]): a constant per robot that tells teammates
//! apart. It is numbered after the outputs, not among the inputs, so that the node numbers of every
//! genome made before it, and the random draws of the operators that pick a node, stay as they were.

use crate::fixed::{ck, squash, VAL_ONE, VAL_SHIFT};
pub use crate::layout::NetHeader;
use crate::rng::Rng;
pub use crate::role::{role_value, ROLE_VALUES};
use bytemuck::{Pod, Zeroable};
use serde::{Deserialize, Serialize};

pub const N_READINGS: usize = crate::layout::N_READINGS as usize;
pub const BIAS: usize = N_READINGS;
pub const N_INPUTS: usize = crate::layout::N_INPUTS as usize;
pub const N_OUTPUTS: usize = crate::layout::N_OUTPUTS as usize;
pub const MAX_HIDDEN: usize = crate::layout::MAX_HIDDEN as usize;
/// Values a network evaluation works on at most: the inputs (readings and bias), then hidden neurons
/// and outputs (`vals` of [`eval`]).
pub const NET_VALUES: usize = crate::layout::NET_VALUES as usize;
/// With weights at most 8 (32768 in Q12), each shifted product is at most 2^15 in magnitude, and 2048 of
/// them sum to at most 2^26: no i32 overflow (docs/NUMERICS.md).
pub const MAX_CONNECTIONS: usize = 2048;
pub const MAX_WEIGHT: f64 = 8.0;
pub const MAX_WEIGHT_Q: i32 = 8 * VAL_ONE;

/// One connection; the weight is Q12.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Connection {
    pub from: u32,
    pub to: u32,
    pub weight: i32,
}

/// A network genome. Weights are held in Q12, so what is saved is exactly what is evaluated.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Genome {
    pub hidden: usize,
    pub connections: Vec<Connection>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConnectionFile {
    from: u32,
    to: u32,
    weight: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct GenomeFile {
    format: String,
    version: u32,
    inputs: usize,
    hidden: usize,
    outputs: usize,
    connections: Vec<ConnectionFile>,
}

/// The network caps of a config (`[net]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NetConfig {
    /// Most hidden neurons a genome may have (at most 256).
    pub max_hidden: u32,
    /// Most connections a genome may have (at most 2048).
    pub max_connections: u32,
}

impl Default for NetConfig {
    fn default() -> Self {
        NetConfig { max_hidden: MAX_HIDDEN as u32, max_connections: MAX_CONNECTIONS as u32 }
    }
}

const FORMAT: &str = "ctf-evo genome";

/// Why a genome (a file, a checkpoint's entry, a genome made in Python) is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GenomeError {
    #[error("{hidden} hidden neurons, at most {max} allowed")]
    TooManyHidden { hidden: usize, max: u32 },
    #[error("{count} connections, at most {max} allowed")]
    TooManyConnections { count: usize, max: u32 },
    #[error("connection {index}: unknown source node {from} (the genome has {nodes} nodes, and the role input {nodes} from version 2 on)")]
    UnknownSource { index: usize, from: u32, nodes: u32 },
    #[error("connection {index}: target node {to} is not a hidden or output neuron ({N_INPUTS}..{nodes})")]
    NotATarget { index: usize, to: u32, nodes: u32 },
    #[error("connection {index}: weight {weight} is outside [-{MAX_WEIGHT}, {MAX_WEIGHT}]")]
    Weight { index: usize, weight: f64 },
    #[error("connection {index}: duplicate connection {from} -> {to}")]
    Duplicate { index: usize, from: u32, to: u32 },
    /// Not JSON of a genome's form (`file`: read as a whole file, else as a value inside another).
    #[error("{}: {message}", if *.file { "not a genome file" } else { "not a genome" })]
    NotAGenome { file: bool, message: String },
    #[error("format is {0:?}, expected {FORMAT:?}")]
    Format(String),
    #[error("version {0} is not supported (expected 1, or 2 with the role input)")]
    Version(u32),
    #[error("{0} inputs, but the sensors give {N_INPUTS} (150 readings and a bias)")]
    Inputs(usize),
    #[error("{0} outputs, but a robot has {N_OUTPUTS} motors")]
    Outputs(usize),
}

impl Genome {
    pub fn nodes(&self) -> usize {
        N_INPUTS + self.hidden + N_OUTPUTS
    }

    /// The role input's node: the one after the outputs, a source only. Its number moves with the
    /// outputs' when hidden neurons are added or removed, as theirs does.
    pub fn role(&self) -> u32 {
        self.nodes() as u32
    }

    /// Whether a connection reads the role input (such a genome is saved as version 2).
    pub fn uses_role(&self) -> bool {
        self.connections.iter().any(|c| c.from == self.role())
    }

    /// Check the genome against the caps and its own structure.
    pub fn validate(&self, caps: &NetConfig) -> Result<(), GenomeError> {
        if self.hidden > caps.max_hidden as usize {
            return Err(GenomeError::TooManyHidden { hidden: self.hidden, max: caps.max_hidden });
        }
        if self.connections.len() > caps.max_connections as usize {
            return Err(GenomeError::TooManyConnections { count: self.connections.len(), max: caps.max_connections });
        }
        let nodes = self.nodes() as u32;
        let mut seen = std::collections::HashSet::new();
        for (i, c) in self.connections.iter().enumerate() {
            if c.from > nodes {
                return Err(GenomeError::UnknownSource { index: i, from: c.from, nodes });
            }
            if c.to < N_INPUTS as u32 || c.to >= nodes {
                return Err(GenomeError::NotATarget { index: i, to: c.to, nodes });
            }
            if c.weight.abs() > MAX_WEIGHT_Q {
                return Err(GenomeError::Weight { index: i, weight: c.weight as f64 / VAL_ONE as f64 });
            }
            if !seen.insert((c.from, c.to)) {
                return Err(GenomeError::Duplicate { index: i, from: c.from, to: c.to });
            }
        }
        Ok(())
    }

    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(&self.to_value()).expect("genome serialises")
    }

    /// The genome file's content as a JSON value (genomes inside checkpoints use the same form).
    pub fn to_value(&self) -> serde_json::Value {
        let f = GenomeFile {
            format: FORMAT.into(),
            // version 1 readers know no role input; a genome without one is saved as they read it
            version: if self.uses_role() { 2 } else { 1 },
            inputs: N_INPUTS,
            hidden: self.hidden,
            outputs: N_OUTPUTS,
            connections: self
                .connections
                .iter()
                .map(|c| ConnectionFile { from: c.from, to: c.to, weight: c.weight as f64 / VAL_ONE as f64 })
                .collect(),
        };
        serde_json::to_value(&f).expect("genome serialises")
    }

    pub fn from_value(v: serde_json::Value, caps: &NetConfig) -> Result<Genome, GenomeError> {
        let f: GenomeFile =
            serde_json::from_value(v).map_err(|e| GenomeError::NotAGenome { file: false, message: e.to_string() })?;
        Genome::from_file(f, caps)
    }

    /// Parse a genome; weights are rounded to the Q12 grid (saved genomes are on it already).
    pub fn from_json(text: &str, caps: &NetConfig) -> Result<Genome, GenomeError> {
        let f: GenomeFile =
            serde_json::from_str(text).map_err(|e| GenomeError::NotAGenome { file: true, message: e.to_string() })?;
        Genome::from_file(f, caps)
    }

    fn from_file(f: GenomeFile, caps: &NetConfig) -> Result<Genome, GenomeError> {
        if f.format != FORMAT {
            return Err(GenomeError::Format(f.format));
        }
        if f.version != 1 && f.version != 2 {
            return Err(GenomeError::Version(f.version));
        }
        if f.inputs != N_INPUTS {
            return Err(GenomeError::Inputs(f.inputs));
        }
        if f.outputs != N_OUTPUTS {
            return Err(GenomeError::Outputs(f.outputs));
        }
        let mut connections = Vec::with_capacity(f.connections.len());
        for (i, c) in f.connections.iter().enumerate() {
            if !c.weight.is_finite() || c.weight.abs() > MAX_WEIGHT {
                return Err(GenomeError::Weight { index: i, weight: c.weight });
            }
            connections.push(Connection { from: c.from, to: c.to, weight: (c.weight * VAL_ONE as f64).round() as i32 });
        }
        let g = Genome { hidden: f.hidden, connections };
        g.validate(caps)?;
        if f.version == 1 {
            if let Some(i) = g.connections.iter().position(|c| c.from == g.role()) {
                let (from, nodes) = (g.role(), g.nodes() as u32);
                return Err(GenomeError::UnknownSource { index: i, from, nodes });
            }
        }
        Ok(g)
    }

    /// A random network (docs/DESIGN.md, "Networks"): `hidden` neurons, a bias connection into each output so the robot
    /// moves, then random connections (any source, hidden or output target) up to `connections` in all,
    /// weights uniform in [-2, 2].
    pub fn random(rng: &mut Rng, hidden: usize, connections: usize) -> Genome {
        let mut g = Genome { hidden, connections: Vec::new() };
        let nodes = g.nodes() as u64;
        let mut seen = std::collections::HashSet::new();
        let weight = |rng: &mut Rng| (rng.range(-2.0, 2.0) * VAL_ONE as f64).round() as i32;
        for o in 0..N_OUTPUTS as u32 {
            let to = (N_INPUTS + hidden) as u32 + o;
            seen.insert((BIAS as u32, to));
            g.connections.push(Connection { from: BIAS as u32, to, weight: weight(rng) });
        }
        let targets = (hidden + N_OUTPUTS) as u64;
        let want = connections.min((nodes * targets) as usize);
        while g.connections.len() < want {
            let from = rng.below(nodes) as u32;
            let to = N_INPUTS as u32 + rng.below(targets) as u32;
            if seen.insert((from, to)) {
                g.connections.push(Connection { from, to, weight: weight(rng) });
            }
        }
        g
    }

    /// A random genome of an initial population (docs/DESIGN.md, "Networks"): 0 to `hidden_max` hidden neurons and
    /// `connections` ± 4 connections; with `connections` 0, none at all (not even from the bias).
    pub fn random_initial(rng: &mut Rng, hidden_max: usize, connections: usize) -> Genome {
        let hidden = rng.below(hidden_max as u64 + 1) as usize;
        if connections == 0 {
            return Genome { hidden, connections: Vec::new() };
        }
        let n = connections.saturating_sub(4) + rng.below(9) as usize;
        Genome::random(rng, hidden, n)
    }

    /// Add a connection from each of the 30 readings of class `class` to each motor output that does not
    /// have one yet, weights uniform in [-2, 2] (`evolve.initial_wiring`).
    pub fn wire_class(&mut self, rng: &mut Rng, class: usize) {
        let outputs = (N_INPUTS + self.hidden) as u32;
        for s in 0..crate::sense::SECTORS as u32 {
            let from = (class * crate::sense::SECTORS) as u32 + s;
            for to in [outputs, outputs + 1] {
                let weight = (rng.range(-2.0, 2.0) * VAL_ONE as f64).round() as i32;
                if !self.connections.iter().any(|c| c.from == from && c.to == to) {
                    self.connections.push(Connection { from, to, weight });
                }
            }
        }
    }

    /// The random genome of `random:SEED`: as an initial population's, with the default sizes (0 to 4
    /// hidden neurons, about 20 connections).
    pub fn random_default(seed: u64) -> Genome {
        Genome::random_initial(&mut Rng::new(seed, 0x4745_4e4f_4d45), 4, 20)
    }
}

/// A packed connection: source node and Q12 weight.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct PackedConn {
    pub src: u32,
    pub weight: i32,
}

/// Inputs a dense row's whole lanes cover: the first 144 (9 × 16 lanes). The last readings and the bias
/// (144..151) are read by loads that end at the last input ([`TAIL`]): a row padded past the inputs (to
/// 160) would load the values at 151.. that the neuron before has just stored, one lane at a time, and
/// the wide load cannot take them from the store buffer and waits for them (about 8 % of the
/// 200-connection network's time, docs/PERFORMANCE.md).
pub const DENSE: usize = 144;
/// Weights after a dense row's first [`DENSE`]: those of the inputs `N_INPUTS - TAIL..N_INPUTS`, zero
/// below [`DENSE`] (counted already), so that a lane width up to 32 reads 144..151 in loads that end
/// at input 150.
pub const TAIL: usize = 32;
/// A neuron with at least this many connections from the inputs gets a dense row.
pub const DENSE_MIN: usize = 16;
/// [`LaneRow::dense`] of a neuron without a dense row.
pub const NO_DENSE: u32 = u32::MAX;

/// A neuron as the lane kernels evaluate it (src/lanes/net.rs): its connections from the inputs as a
/// dense row of [`DENSE`] + [`TAIL`] weights (zero where it has none, which adds nothing to the sum), read with
/// whole-lane loads instead of one gather per connection, and the rest of its connections sparse.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LaneRow {
    /// Offset of the row in [`PackedNets::dense`], or [`NO_DENSE`] (then `rest` holds every connection).
    pub dense: u32,
    /// `[first, end)` into [`PackedNets::rest`].
    pub rest: [u32; 2],
}

/// Many genomes in CSR form: per genome its neurons (hidden then outputs, in evaluation order), per
/// neuron the range of its incoming connections; and the same neurons as [`LaneRow`]s.
#[derive(Debug, Clone, Default)]
pub struct PackedNets {
    pub headers: Vec<NetHeader>,
    /// `[first, end)` into `conns`, one per neuron.
    pub neurons: Vec<[u32; 2]>,
    pub conns: Vec<PackedConn>,
    /// One per neuron, as `neurons`.
    pub lane_rows: Vec<LaneRow>,
    pub dense: Vec<i32>,
    pub rest: Vec<PackedConn>,
}

impl PackedNets {
    /// Append a genome; returns its index.
    pub fn push(&mut self, g: &Genome) -> u32 {
        let idx = self.headers.len() as u32;
        self.headers.push(NetHeader {
            neuron_offset: self.neurons.len() as u32,
            hidden: g.hidden as u32,
            _pad: [0; 2],
        });
        let mut by_target: Vec<&Connection> = g.connections.iter().collect();
        by_target.sort_by_key(|c| c.to); // stable: connections of one neuron keep their order
        let mut it = by_target.into_iter().peekable();
        for n in 0..(g.hidden + N_OUTPUTS) as u32 {
            let first = self.conns.len() as u32;
            while let Some(c) = it.next_if(|c| c.to == N_INPUTS as u32 + n) {
                self.conns.push(PackedConn { src: c.from, weight: c.weight });
            }
            self.push_neuron(first);
        }
        idx
    }

    /// Append genome `idx` of another packing (to split a batch); returns its index here.
    pub fn push_packed(&mut self, other: &PackedNets, idx: u32) -> u32 {
        let h = other.headers[idx as usize];
        let n = h.hidden as usize + N_OUTPUTS;
        let new = self.headers.len() as u32;
        self.headers.push(NetHeader { neuron_offset: self.neurons.len() as u32, hidden: h.hidden, _pad: [0; 2] });
        for &[a, b] in &other.neurons[h.neuron_offset as usize..h.neuron_offset as usize + n] {
            let first = self.conns.len() as u32;
            self.conns.extend_from_slice(&other.conns[a as usize..b as usize]);
            self.push_neuron(first);
        }
        new
    }

    /// Close the neuron whose connections are `conns[first..]`: its range and its [`LaneRow`].
    fn push_neuron(&mut self, first: u32) {
        let end = self.conns.len() as u32;
        self.neurons.push([first, end]);
        let conns = &self.conns[first as usize..end as usize];
        let from_inputs = |c: &&PackedConn| (c.src as usize) < N_INPUTS;
        let start = self.rest.len() as u32;
        let dense = if conns.iter().filter(from_inputs).count() >= DENSE_MIN {
            let at = self.dense.len();
            self.dense.resize(at + DENSE + TAIL, 0);
            for c in conns.iter().filter(from_inputs) {
                let src = c.src as usize;
                let i = if src < DENSE { src } else { DENSE + src + TAIL - N_INPUTS };
                self.dense[at + i] = c.weight;
            }
            self.rest.extend(conns.iter().filter(|c| !from_inputs(c)));
            at as u32
        } else {
            self.rest.extend_from_slice(conns);
            NO_DENSE
        };
        self.lane_rows.push(LaneRow { dense, rest: [start, self.rest.len() as u32] });
    }

    /// Persistent values per robot for genome `idx`: hidden neurons and outputs.
    pub fn state_size(&self, idx: u32) -> usize {
        self.headers[idx as usize].hidden as usize + N_OUTPUTS
    }
}

/// A neuron's new value from its sum: squashed for a hidden neuron; for a motor output clamped to
/// [-1, 1], marking `saturated` where the raw sum left it.
#[inline(always)]
pub fn neuron_value(sum: i32, hidden: bool, squash_table: &[i32], saturated: &mut bool) -> i32 {
    if hidden {
        squash(sum, squash_table)
    } else {
        *saturated |= sum.abs() > VAL_ONE;
        sum.clamp(-VAL_ONE, VAL_ONE)
    }
}

/// The sum of a neuron's terms `(weight · value) >> 12` over `conns`, in four running sums so that the
/// adds do not wait on each other: the same total in any order, as every partial sum stays far inside
/// i32 (below 2^26, see [`MAX_CONNECTIONS`]).
#[inline(always)]
pub fn sparse_sum(conns: &[PackedConn], vals: &[i32]) -> i32 {
    let term = |c: &PackedConn| ck::mul(c.weight, vals[c.src as usize]) >> VAL_SHIFT;
    let mut quads = conns.chunks_exact(4);
    let mut acc = [0i32; 4];
    for q in &mut quads {
        for (s, c) in acc.iter_mut().zip(q) {
            *s = ck::add(*s, term(c));
        }
    }
    for c in quads.remainder() {
        acc[0] = ck::add(acc[0], term(c));
    }
    ck::add(ck::add(acc[0], acc[1]), ck::add(acc[2], acc[3]))
}

/// Evaluate one network step (docs/DESIGN.md, "Networks"). `vals[..151]` holds this step's inputs,
/// `vals[151..]` the previous values of the neurons and after them the role input
/// (`vals[151 + hidden + 2]`); neurons are updated in place in index order, so a source computed
/// earlier in this step gives its new value and any other its previous one. Each product is shifted to
/// Q12 before summing (see [`MAX_CONNECTIONS`]). Returns the motor commands (Q12, clamped to [-1, 1])
/// and whether a raw output left [-1, 1].
pub fn eval(nets: &PackedNets, idx: u32, vals: &mut [i32], squash_table: &[i32]) -> (i32, i32, bool) {
    let h = nets.headers[idx as usize];
    let hidden = h.hidden as usize;
    let mut saturated = false;
    for n in 0..hidden + N_OUTPUTS {
        let [a, b] = nets.neurons[h.neuron_offset as usize + n];
        let sum = sparse_sum(&nets.conns[a as usize..b as usize], vals);
        vals[N_INPUTS + n] = neuron_value(sum, n < hidden, squash_table, &mut saturated);
    }
    (vals[N_INPUTS + hidden], vals[N_INPUTS + hidden + 1], saturated)
}
