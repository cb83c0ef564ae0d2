//! shaders/layout.wgsl on the CPU: a robot's values as `think` holds them.

use crate::layout::{N_READINGS, PACKED_READINGS, PACKED_VALUES};

/// A robot's values as `think` holds them (shaders/layout.wgsl `vals`): the readings two to a word,
/// then the bias, hidden and output neurons one to a word.
pub type Vals = [i32; PACKED_VALUES as usize];

/// shaders/layout.wgsl `val_at`.
pub fn val_at(vals: &Vals, i: u32) -> i32 {
    if i < N_READINGS {
        (vals[(i >> 1) as usize] >> ((i & 1) << 4)) & 0xffff
    } else {
        vals[(i - PACKED_READINGS) as usize]
    }
}
