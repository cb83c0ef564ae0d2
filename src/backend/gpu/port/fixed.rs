//! shaders/fixed.wgsl on the CPU: the squash of a hidden neuron's sum.

use crate::layout::SQUASH_AT;

/// shaders/fixed.wgsl `squash`, reading the squash table at `SQUASH_AT` of the shaders' lookup table.
pub fn squash(sum: i32, lookup: &[i32]) -> i32 {
    let s = sum.clamp(-32768, 32767);
    let i = ((s >> 4) + 2048) as usize;
    let frac = s & 15;
    let (lo, hi) = (lookup[SQUASH_AT as usize + i], lookup[SQUASH_AT as usize + i + 1]);
    lo + (((hi - lo) * frac) >> 4)
}
