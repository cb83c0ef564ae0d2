//! Seeded randomness with algorithms that stay fixed: PCG64 (rand_pcg) constructed from SplitMix64-mixed
//! seeds, and our own range reduction, so that an old seed gives the same games in every later version.

use rand::RngCore;
use rand_pcg::Pcg64;

/// SplitMix64 finaliser: spreads nearby seeds (1, 2, 3, ...) over the whole state space.
pub fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Derive the seed of item `index` of a stream seeded with `seed` (e.g. game i of `play --seed S`).
pub fn derive(seed: u64, index: u64) -> u64 {
    mix(mix(seed) ^ mix(index.wrapping_add(0x1234_5678)))
}

pub struct Rng(Pcg64);

impl Rng {
    /// A generator for `seed` in the stream `stream` (different purposes use different streams).
    pub fn new(seed: u64, stream: u64) -> Rng {
        let state = ((mix(seed) as u128) << 64) | mix(seed ^ 0xa5a5_a5a5_a5a5_a5a5) as u128;
        Rng(Pcg64::new(state, ((mix(stream) as u128) << 64) | 1))
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// Uniform in `0..n` (n > 0) by multiply-shift; the bias is below n / 2^64.
    pub fn below(&mut self, n: u64) -> u64 {
        ((self.next_u64() as u128 * n as u128) >> 64) as u64
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_stable_and_distinct() {
        let mut a = Rng::new(1, 0);
        let mut b = Rng::new(1, 0);
        let mut c = Rng::new(1, 1);
        let xa: Vec<u64> = (0..4).map(|_| a.next_u64()).collect();
        let xb: Vec<u64> = (0..4).map(|_| b.next_u64()).collect();
        let xc: Vec<u64> = (0..4).map(|_| c.next_u64()).collect();
        assert_eq!(xa, xb);
        assert_ne!(xa, xc);
        for _ in 0..1000 {
            assert!(a.below(7) < 7);
            let u = a.unit();
            assert!((0.0..1.0).contains(&u));
        }
    }
}
