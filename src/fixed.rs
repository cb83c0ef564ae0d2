//! Fixed-point formats and the lookup tables every backend shares (docs/NUMERICS.md).
//!
//! The tables are generated here by integer-only code (i128 Taylor series in Q60), so they are the same
//! bytes on every platform; the GPU backend uploads these very arrays instead of computing its own.

use std::sync::OnceLock;

/// Positions are stored in Q16: 1 world unit = 65536. Worlds are at most 256 units a side, so a
/// coordinate stays below 2^24.
pub const POS_SHIFT: u32 = 16;
pub const POS_ONE: i32 = 1 << POS_SHIFT;
/// Geometry (ray marching, circle tests, collisions) works in Q10, obtained from Q16 by `>> 6`, so that
/// squared distances over the sensing range (< 65 units) fit in i32.
pub const GEO_SHIFT: u32 = 10;
pub const GEO_ONE: i32 = 1 << GEO_SHIFT;
/// Headings are binary angles: 65536 per turn, kept in `0..65536`.
pub const ANGLE_BITS: u32 = 16;
pub const ANGLE_ONE_TURN: i32 = 1 << ANGLE_BITS;
pub const ANGLE_MASK: i32 = ANGLE_ONE_TURN - 1;
/// The direction table has 4096 entries per turn; a heading indexes it by its top 12 bits (rounded).
pub const TRIG_BITS: u32 = 12;
pub const TRIG_SIZE: usize = 1 << TRIG_BITS;
/// Directions (cosine, sine) are Q14: a unit vector has components in `-16384..=16384`.
pub const DIR_SHIFT: u32 = 14;
pub const DIR_ONE: i32 = 1 << DIR_SHIFT;
/// Network values, weights, sensor readings and motor commands are Q12: 1.0 = 4096.
pub const VAL_SHIFT: u32 = 12;
pub const VAL_ONE: i32 = 1 << VAL_SHIFT;
/// The squashing table covers sums in [-8, 8) in steps of 16 Q12 units (1/256), interpolated linearly.
pub const SQUASH_SIZE: usize = 4096;
pub const SQUASH_STEP_SHIFT: u32 = 4;

/// The step's fixed-point arithmetic (docs/NUMERICS.md): the products, sums and shifts whose bounds
/// docs/NUMERICS.md proves go through these. With the `overflow-checks` feature, which every `cargo
/// test` and `cargo bench` build has (the crate's dev-dependency on itself turns it on), one that
/// leaves i32 panics, naming the operands; without it (what `cargo build --release` gives users) they
/// wrap, as the shaders do, and cost nothing over the plain operators.
pub mod ck {
    /// Whether this build checks (true in every test build).
    pub const CHECKED: bool = cfg!(feature = "overflow-checks");

    /// The checked result where this build checks (panicking, naming the operation, on overflow),
    /// else the wrapped one; the unused one compiles away.
    #[inline(always)]
    fn pick(checked: Option<i32>, wrapped: i32, a: i32, op: &str, b: i64) -> i32 {
        if CHECKED {
            checked.unwrap_or_else(|| panic!("i32 overflow in the step: {a} {op} {b}"))
        } else {
            wrapped
        }
    }

    #[inline(always)]
    pub fn mul(a: i32, b: i32) -> i32 {
        pick(a.checked_mul(b), a.wrapping_mul(b), a, "*", b as i64)
    }

    #[inline(always)]
    pub fn add(a: i32, b: i32) -> i32 {
        pick(a.checked_add(b), a.wrapping_add(b), a, "+", b as i64)
    }

    #[inline(always)]
    pub fn sub(a: i32, b: i32) -> i32 {
        pick(a.checked_sub(b), a.wrapping_sub(b), a, "-", b as i64)
    }

    /// `a << k`, checked for the value leaving i32 (the plain operator checks only `k`).
    #[inline(always)]
    pub fn shl(a: i32, k: u32) -> i32 {
        pick(a.checked_mul(1 << k), a.wrapping_shl(k), a, "<<", k as i64)
    }
}

/// π in Q60 (rounded), from a 60-digit decimal expansion.
const PI_Q60: i128 = 3_622_009_729_038_561_421;
const Q60: i128 = 1 << 60;

fn mul_q60(a: i128, b: i128) -> i128 {
    // |a|, |b| <= 2^62 here, so the product fits i128 (2^124 < 2^127).
    (a * b) >> 60
}

/// sin and cos of `x` (Q60, |x| <= π/2) by Taylor series; error far below 2^-40.
fn sin_cos_q60(x: i128) -> (i128, i128) {
    let x2 = mul_q60(x, x);
    let (mut s, mut term_s) = (x, x);
    let (mut c, mut term_c) = (Q60, Q60);
    for n in 1..40i128 {
        term_s = -mul_q60(term_s, x2) / ((2 * n) * (2 * n + 1));
        term_c = -mul_q60(term_c, x2) / ((2 * n - 1) * (2 * n));
        s += term_s;
        c += term_c;
        if term_s == 0 && term_c == 0 {
            break;
        }
    }
    (s, c)
}

/// Round a Q60 value to a Q`bits` integer, halves away from zero.
fn round_q60(v: i128, bits: u32) -> i32 {
    let shift = 60 - bits;
    let half = 1i128 << (shift - 1);
    let r = if v >= 0 { (v + half) >> shift } else { -((-v + half) >> shift) };
    r as i32
}

/// `exp(-z)` for `0 <= z <= 16` (Q60): series on z/16, then squared four times.
fn exp_neg_q60(z: i128) -> i128 {
    let y = z / 16;
    let (mut sum, mut term) = (Q60, Q60);
    for n in 1..60i128 {
        term = -mul_q60(term, y) / n;
        sum += term;
        if term == 0 {
            break;
        }
    }
    for _ in 0..4 {
        sum = mul_q60(sum, sum);
    }
    sum
}

/// The shared tables: direction cosines/sines and the squashing function.
pub struct Tables {
    /// `cos[k]` = round(16384 · cos(2πk/4096)), Q14.
    pub cos: Vec<i32>,
    /// `sin[k]` = round(16384 · sin(2πk/4096)), Q14.
    pub sin: Vec<i32>,
    /// `squash[i]` = round(4096 · tanh((i - 2048)/256)), Q12, for i in 0..=4096 (one extra entry so
    /// interpolation at the top never reads past the end).
    pub squash: Vec<i32>,
}

fn build_tables() -> Tables {
    // Quarter wave 0..=1024, then symmetry, so sin/cos are exactly antisymmetric and periodic.
    let quarter: Vec<(i32, i32)> = (0..=1024i128)
        .map(|k| {
            let x = PI_Q60 * k / 2048; // k · (π/2) / 1024
            let (s, c) = sin_cos_q60(x);
            (round_q60(s, DIR_SHIFT), round_q60(c, DIR_SHIFT))
        })
        .collect();
    let mut sin = vec![0i32; TRIG_SIZE];
    let mut cos = vec![0i32; TRIG_SIZE];
    for k in 0..TRIG_SIZE {
        let q = k / 1024;
        let r = k % 1024;
        let (s, c) = match q {
            0 => (quarter[r].0, quarter[r].1),
            1 => (quarter[1024 - r].0, -quarter[1024 - r].1),
            2 => (-quarter[r].0, -quarter[r].1),
            _ => (-quarter[1024 - r].0, quarter[1024 - r].1),
        };
        sin[k] = s;
        cos[k] = c;
    }
    let squash = (0..=SQUASH_SIZE as i128)
        .map(|i| {
            let x = (i - 2048) * Q60 / 256; // Q60
            let ax = x.abs();
            let t = exp_neg_q60(2 * ax);
            let th = (Q60 - t) * Q60 / (Q60 + t);
            round_q60(if x < 0 { -th } else { th }, VAL_SHIFT)
        })
        .collect();
    Tables { cos, sin, squash }
}

/// The process-wide tables (built once, about 1 ms).
pub fn tables() -> &'static Tables {
    static T: OnceLock<Tables> = OnceLock::new();
    T.get_or_init(build_tables)
}

/// Table index of a binary-angle heading (rounded to the nearest of 4096 directions).
#[inline]
pub fn trig_index(angle: i32) -> usize {
    (((angle + (1 << (ANGLE_BITS - TRIG_BITS - 1))) >> (ANGLE_BITS - TRIG_BITS)) & (TRIG_SIZE as i32 - 1)) as usize
}

/// The tanh-like squashing of a Q12 sum: table lookup with linear interpolation, saturating at ±8.
/// Bounds: the result is in [-4096, 4096]; `(hi - lo) * frac` < 4096 · 16.
#[inline]
pub fn squash(sum: i32, table: &[i32]) -> i32 {
    let s = sum.clamp(-8 * VAL_ONE, 8 * VAL_ONE - 1);
    let i = ((s >> SQUASH_STEP_SHIFT) + 2048) as usize;
    let frac = s & ((1 << SQUASH_STEP_SHIFT) - 1);
    let lo = table[i];
    let hi = table[i + 1];
    lo + (ck::mul(hi - lo, frac) >> SQUASH_STEP_SHIFT)
}

/// Floor of the square root of a non-negative integer, bit by bit (the shader uses the same loop).
#[inline]
pub fn isqrt(v: i32) -> i32 {
    debug_assert!(v >= 0);
    let mut x = v as u32;
    let mut res = 0u32;
    let mut bit = 1u32 << 30;
    while bit > x {
        bit >>= 2;
    }
    while bit != 0 {
        if x >= res + bit {
            x -= res + bit;
            res = (res >> 1) + bit;
        } else {
            res >>= 1;
        }
        bit >>= 2;
    }
    res as i32
}

/// A world length in Q16 from a float (setup only, never in the step).
pub fn to_pos(v: f64) -> i32 {
    (v * POS_ONE as f64).round() as i32
}

/// A world length in Q10 from a float (setup only).
pub fn to_geo(v: f64) -> i32 {
    (v * GEO_ONE as f64).round() as i32
}

/// A Q16 length as a float.
pub fn pos_to_f64(v: i32) -> f64 {
    v as f64 / POS_ONE as f64
}

/// 64-bit FNV-1a, used for `state_hash`: simple, stable and the same everywhere.
pub fn fnv1a(bytes: &[u8], mut h: u64) -> u64 {
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}
pub const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trig_table_matches_f64_within_one_lsb() {
        let t = tables();
        let mut exact = 0;
        for k in 0..TRIG_SIZE {
            let a = 2.0 * std::f64::consts::PI * k as f64 / TRIG_SIZE as f64;
            let (s, c) = ((a.sin() * 16384.0).round() as i32, (a.cos() * 16384.0).round() as i32);
            assert!((t.sin[k] - s).abs() <= 1 && (t.cos[k] - c).abs() <= 1, "k={k}");
            exact += (t.sin[k] == s && t.cos[k] == c) as usize;
        }
        assert!(exact > TRIG_SIZE - 8, "only {exact} entries exact");
        assert_eq!((t.sin[1024], t.cos[1024]), (16384, 0));
        assert_eq!((t.sin[2048], t.cos[2048]), (0, -16384));
    }

    #[test]
    fn squash_table_is_tanh_and_odd() {
        let t = tables();
        for i in 0..=SQUASH_SIZE {
            let x = (i as f64 - 2048.0) / 256.0;
            assert!((t.squash[i] - (x.tanh() * 4096.0).round() as i32).abs() <= 1, "i={i}");
        }
        for s in [-40000, -5000, -17, -1, 0, 1, 17, 5000, 40000] {
            let v = squash(s, &t.squash);
            assert!((-4096..=4096).contains(&v));
            let exact = ((s as f64 / 4096.0).tanh() * 4096.0) as i32;
            assert!((v - exact).abs() <= 3, "squash({s})={v} vs {exact}");
        }
        // monotone
        let mut prev = i32::MIN;
        for s in (-40000..40000).step_by(7) {
            let v = squash(s, &t.squash);
            assert!(v >= prev);
            prev = v;
        }
    }

    #[test]
    fn isqrt_is_floor_sqrt() {
        for v in (0..200_000).chain([i32::MAX - 1, i32::MAX, 1 << 30]) {
            let r = isqrt(v) as i64;
            assert!(r * r <= v as i64 && (r + 1) * (r + 1) > v as i64, "v={v}");
        }
    }

    #[test]
    fn trig_index_rounds_and_wraps() {
        assert_eq!(trig_index(0), 0);
        assert_eq!(trig_index(7), 0);
        assert_eq!(trig_index(8), 1);
        assert_eq!(trig_index(65535), 0);
        assert_eq!(trig_index(16384), 1024);
    }
}
