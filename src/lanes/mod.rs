//! The CPU backend's SIMD paths: the sensing and the networks written once over a lane type
//! ([`vector::I32s`]; [`sense`], [`net`]), compiled three ways and chosen at run time. `scalar` is the reference, the mirror of
//! the shaders; `avx2` runs the lane kernels 16 wide, as two 8-lane registers side by side
//! ([`vector::Pair`]: one half's gathers overlap the other's; 8 wide alone was 7 % slower), inside a
//! function compiled with AVX2; `avx512` 16 wide in one AVX-512 register, but for the wall walk, 32
//! wide in two side by side for the same reason (`I32s::Walk`; about 1.1× the step on a Zen 5 EPYC,
//! docs/PERFORMANCE.md). Every path gives the
//! same state, readings and outcomes bit for bit (tests/lanes.rs runs each path this machine has
//! against the reference).
//!
//! `CTF_SIMD=scalar|avx2|avx512` forces a path (an error if the machine lacks it); unset, empty or
//! `auto`, the widest the machine has is used.

pub mod net;
pub mod sense;
pub mod vector;

use crate::game::{Batch, WorldHeader};
use anyhow::{bail, Result};
use std::fmt;
use vector::{I32s, Portable};

/// What the lane kernels read besides the batch, made once for a batch: the worlds' cells by blocks
/// ([`crate::blocks::cell_blocks`]: a header per world and the words) and the ray offsets padded
/// to whole lanes (the slots past the fan's end repeat its last ray).
pub struct LaneTables {
    pub worlds: Vec<WorldHeader>,
    pub words: Vec<u32>,
    pub ray_slots: [i32; sense::SLOTS],
}

impl LaneTables {
    pub fn of(batch: &Batch) -> LaneTables {
        let (worlds, words) = crate::blocks::cell_blocks(batch);
        let n = batch.ray_offsets.len();
        let mut ray_slots = [batch.ray_offsets[n - 1]; sense::SLOTS];
        ray_slots[..n].copy_from_slice(&batch.ray_offsets);
        LaneTables { worlds, words, ray_slots }
    }
}

/// Which instructions the CPU backend's kernels run on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SimdPath {
    /// The reference kernels, one ray at a time.
    Scalar,
    /// The lane kernels, 16 lanes in two AVX2 registers.
    Avx2,
    /// The lane kernels, 16 lanes, AVX-512 (F, BW, VL, DQ); the wall walk 32 in two registers.
    Avx512,
}

impl SimdPath {
    pub const ALL: [SimdPath; 3] = [SimdPath::Scalar, SimdPath::Avx2, SimdPath::Avx512];

    pub fn name(self) -> &'static str {
        match self {
            SimdPath::Scalar => "scalar",
            SimdPath::Avx2 => "avx2",
            SimdPath::Avx512 => "avx512",
        }
    }

    /// Whether this machine can run the path.
    pub fn available(self) -> bool {
        match self {
            SimdPath::Scalar => true,
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx2 => std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma"),
            #[cfg(target_arch = "x86_64")]
            SimdPath::Avx512 => {
                std::arch::is_x86_feature_detected!("avx512f")
                    && std::arch::is_x86_feature_detected!("avx512bw")
                    && std::arch::is_x86_feature_detected!("avx512vl")
                    && std::arch::is_x86_feature_detected!("avx512dq")
                    && SimdPath::Avx2.available()
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The paths this machine can run, narrowest first.
    pub fn available_paths() -> Vec<SimdPath> {
        SimdPath::ALL.into_iter().filter(|p| p.available()).collect()
    }

    /// The widest path this machine has.
    pub fn best() -> SimdPath {
        *SimdPath::available_paths().last().expect("the scalar path is always available")
    }

    /// The path a name asks for, if this machine has it.
    pub fn parse(name: &str) -> Result<SimdPath> {
        let Some(p) = SimdPath::ALL.into_iter().find(|p| p.name() == name) else {
            bail!("unknown SIMD path {name:?}: expected scalar, avx2 or avx512");
        };
        if !p.available() {
            bail!("SIMD path {name} is not available on this machine (it has {})", names(&SimdPath::available_paths()));
        }
        Ok(p)
    }

    /// `CTF_SIMD`'s path if set (an error if it names one this machine lacks), else the widest.
    pub fn from_env() -> Result<SimdPath> {
        match std::env::var("CTF_SIMD") {
            Ok(v) if !v.is_empty() && v != "auto" => SimdPath::parse(&v).map_err(|e| anyhow::anyhow!("CTF_SIMD: {e}")),
            _ => Ok(SimdPath::best()),
        }
    }
}

fn names(paths: &[SimdPath]) -> String {
    paths.iter().map(|p| p.name()).collect::<Vec<_>>().join(", ")
}

impl fmt::Display for SimdPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Run `work` (a kernel generic over its lane width, `#[inline(always)]` all the way down) compiled
/// for `path`: the closure is inlined into a function that enables the path's instructions, so the
/// lane loops inside it are vectorised with them.
#[inline(always)]
pub fn dispatch<R>(path: SimdPath, work: impl LaneWork<Output = R>) -> R {
    match path {
        SimdPath::Scalar => work.run::<Portable<1>>(),
        #[cfg(target_arch = "x86_64")]
        SimdPath::Avx2 => {
            assert!(path.available(), "the AVX2 path on a machine without AVX2");
            // SAFETY: the function's only requirement is the instructions it is compiled for, which
            // the assertion above has just detected on this machine.
            #[allow(unsafe_code)]
            unsafe {
                x86::avx2(work)
            }
        }
        #[cfg(target_arch = "x86_64")]
        SimdPath::Avx512 => {
            assert!(path.available(), "the AVX-512 path on a machine without AVX-512");
            // SAFETY: as above, for AVX-512.
            #[allow(unsafe_code)]
            unsafe {
                x86::avx512(work)
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        _ => unreachable!("only the scalar path exists off x86-64"),
    }
}

/// Work written once for any lane type `V`; `V::N == 1` (the scalar path) means the reference
/// kernels.
pub trait LaneWork {
    type Output;
    fn run<V: I32s>(self) -> Self::Output;
}

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::vector::x86::{Avx2, Avx512};
    use super::vector::Pair;
    use super::LaneWork;

    #[target_feature(enable = "avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
    pub fn avx2<W: LaneWork>(work: W) -> W::Output {
        work.run::<Pair<Avx2>>()
    }

    #[target_feature(enable = "avx512f,avx512bw,avx512vl,avx512dq,avx2,fma,bmi1,bmi2,lzcnt,popcnt")]
    pub fn avx512<W: LaneWork>(work: W) -> W::Output {
        work.run::<Avx512>()
    }
}
