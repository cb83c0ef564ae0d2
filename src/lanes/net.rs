//! [`crate::net::eval`] with lanes: a neuron's connections from the inputs are read from its
//! dense row ([`crate::net::LaneRow`]) a lane of weights and values at a time, the rest as in the
//! reference ([`crate::net::sparse_sum`]). The same result bit for bit: each term is
//! `(weight · value) >> 12` as there (a zero weight gives 0), and the terms' order does not change an
//! integer sum whose partial sums all stay inside i32 (below 2^26, see [`crate::net::MAX_CONNECTIONS`]).

use super::vector::I32s;
use crate::fixed::{ck, VAL_SHIFT};
use crate::net::{neuron_value, sparse_sum, PackedNets, DENSE, NO_DENSE, N_INPUTS, N_OUTPUTS, TAIL};

/// [`crate::net::eval`] for lane type `V` (`vals` as there, at least [`DENSE`] long).
#[inline(always)]
pub fn eval<V: I32s>(nets: &PackedNets, idx: u32, vals: &mut [i32], squash_table: &[i32]) -> (i32, i32, bool) {
    let h = nets.headers[idx as usize];
    let hidden = h.hidden as usize;
    let mut saturated = false;
    for n in 0..hidden + N_OUTPUTS {
        let row = nets.lane_rows[h.neuron_offset as usize + n];
        let mut sum = 0i32;
        if row.dense != NO_DENSE {
            let w = &nets.dense[row.dense as usize..row.dense as usize + DENSE];
            let mut acc = V::splat(0);
            // whole lanes (8 and 16 divide DENSE), then, at the portable widths that do not, the tail
            let whole = DENSE / V::N * V::N;
            for c in (0..whole).step_by(V::N) {
                acc = acc.add(V::load(&w[c..]).mul(V::load(&vals[c..])).shr(VAL_SHIFT));
            }
            // the inputs DENSE..N_INPUTS in loads ending at the last input, the row's tail zero where
            // they reach below DENSE
            let tail = &nets.dense[row.dense as usize + DENSE..row.dense as usize + DENSE + TAIL];
            const { assert!(V::N <= TAIL) };
            let first = N_INPUTS - (N_INPUTS - DENSE).div_ceil(V::N) * V::N;
            for c in (first..N_INPUTS).step_by(V::N) {
                let t = V::load(&tail[c + TAIL - N_INPUTS..]);
                acc = acc.add(t.mul(V::load(&vals[c..])).shr(VAL_SHIFT));
            }
            sum = (whole..DENSE).fold(acc.sum(), |s, c| ck::add(s, ck::mul(w[c], vals[c]) >> VAL_SHIFT));
        }
        let rest = sparse_sum(&nets.rest[row.rest[0] as usize..row.rest[1] as usize], vals);
        sum = ck::add(sum, rest);
        vals[N_INPUTS + n] = neuron_value(sum, n < hidden, squash_table, &mut saturated);
    }
    (vals[N_INPUTS + hidden], vals[N_INPUTS + hidden + 1], saturated)
}
