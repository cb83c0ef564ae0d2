//! The CPU backend's SIMD paths (src/lanes) against the scalar reference, bit for bit: every path this
//! machine has plays the conformance suite, the sensing configurations and the pinned run exactly as
//! the reference does, and the lane kernels, at every width, give the reference's readings for every
//! robot at every step of many games and the reference's network outputs and states.

mod common;

use common::{all_worlds, conformance, mixed_specs};
use ctf_evo::backend::cpu::CpuBackend;
use ctf_evo::backend::Backend;
use ctf_evo::game::{Batch, RUNNING};
use ctf_evo::lanes::vector::{I32s, Portable};
use ctf_evo::lanes::{dispatch, LaneTables, LaneWork, SimdPath};
use ctf_evo::net::{Genome, PackedNets, NET_VALUES, NO_DENSE, N_READINGS};
use ctf_evo::rng::Rng;
use ctf_evo::sense;
use ctf_evo::step::split_games;
use std::process::Command;

fn paths() -> Vec<SimdPath> {
    SimdPath::available_paths()
}

#[test]
fn every_path_conforms() {
    common::notice(&format!("SIMD paths on this machine: {:?}", paths()));
    for path in paths() {
        let games = conformance(&CpuBackend::with_path(Some(2), path).unwrap(), 24, 300);
        assert!(games >= 24 * 8);
    }
}

/// Batches across every world under sensing settings the defaults do not use: one to four rays per
/// sector, short and long ranges, small and large circles.
fn sensing_batches() -> Vec<Batch> {
    let worlds = all_worlds();
    let mut out = Vec::new();
    for (i, (rps, range, radius)) in
        [(1, 12.0, 0.35), (2, 1.0, 0.1), (3, 30.0, 0.49), (4, 12.0, 0.2), (4, 30.0, 0.35)].into_iter().enumerate()
    {
        let (mut cfg, specs) = mixed_specs(1 + i as u32, 2 * worlds.len(), 150, 40 + i as u64, worlds.len());
        cfg.sense.rays_per_sector = rps;
        cfg.sense.range = range;
        cfg.game.robot_radius = radius;
        cfg.game.goal_radius = radius;
        cfg.game.capture_radius = 2.0 * radius + 0.2;
        out.push(Batch::new(&cfg.validated().unwrap(), &worlds, &specs).unwrap());
    }
    out
}

#[test]
fn every_path_plays_every_sensing_setting_as_the_reference() {
    let reference = CpuBackend::with_path(Some(1), SimdPath::Scalar).unwrap();
    for (i, batch) in sensing_batches().into_iter().enumerate() {
        let mut want = batch.clone();
        reference.play(&mut want).unwrap();
        for path in paths() {
            let mut got = batch.clone();
            CpuBackend::with_path(Some(2), path).unwrap().play(&mut got).unwrap();
            common::assert_same(&want, &got, &format!("sensing setting {i} on {path}"));
        }
    }
}

/// Every robot's readings of every running game of a batch, by the reference or by the lane kernel of
/// type `V` (compiled for the path `dispatch` is given).
struct Readings<'a> {
    batch: &'a mut Batch,
    reference: bool,
}

impl LaneWork for Readings<'_> {
    type Output = Vec<[i32; N_READINGS]>;
    #[inline(always)]
    fn run<V: I32s>(self) -> Self::Output {
        let tables = LaneTables::of(self.batch);
        let (sh, parts) = split_games(self.batch, Some(&tables));
        let mut all = Vec::new();
        for (g, r, _) in parts {
            if g.outcome != RUNNING {
                continue;
            }
            let w = &sh.worlds[g.world as usize];
            for me in 0..r.len() {
                let mut out = [0i32; N_READINGS];
                if self.reference {
                    sense::sense(sh.params, w, sh.cells, g, r, me, sh.ray_offsets, &mut out);
                } else {
                    ctf_evo::lanes::sense::sense::<V>(sh.params, &tables, g, r, me, &mut out);
                }
                all.push(out);
            }
        }
        all
    }
}

/// The lane kernel at a width, compiled without any target feature (to test widths this machine has
/// no instructions for, such as the `avx512` path's 32).
fn readings_at_width<const W: usize>(batch: &mut Batch) -> Vec<[i32; N_READINGS]> {
    Readings { batch, reference: false }.run::<Portable<W>>()
}

#[test]
fn lane_readings_equal_the_reference_every_step() {
    let reference = CpuBackend::with_path(Some(1), SimdPath::Scalar).unwrap();
    let mut compared = 0usize;
    for mut batch in sensing_batches().into_iter().chain([common::mixed(3, 30, 200, 5)]) {
        while batch.games.iter().any(|g| g.outcome == RUNNING) {
            let want = Readings { batch: &mut batch, reference: true }.run::<Portable<1>>();
            for (w, got) in [
                (4, readings_at_width::<4>(&mut batch)),
                (8, readings_at_width::<8>(&mut batch)),
                (16, readings_at_width::<16>(&mut batch)),
                (32, readings_at_width::<32>(&mut batch)),
            ] {
                assert_eq!(want, got, "lane width {w}");
            }
            for path in paths() {
                let got = dispatch(path, Readings { batch: &mut batch, reference: false });
                assert_eq!(want, got, "path {path}");
            }
            compared += want.len();
            reference.play_steps(&mut batch, 7).unwrap();
        }
    }
    // some readings of every class were non-zero, so the comparison saw hits, not only empty sectors
    assert!(compared > 10_000, "{compared} robot-senses compared");
}

#[test]
fn the_pinned_run_is_unchanged_on_every_path() {
    for path in paths() {
        let out = Command::new(env!("CARGO_BIN_EXE_ctf"))
            .args([&common::PINNED_PLAY[..], &["--backend", "cpu"]].concat())
            .env("CTF_SIMD", path.name())
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["state_hash"], common::PINNED_STATE_HASH, "path {path}");
        assert!(v["backend"].as_str().unwrap_or("").contains(path.name()), "the backend's name says the path: {v}");
    }
}

#[test]
fn an_unavailable_or_unknown_path_is_refused() {
    let out = Command::new(env!("CARGO_BIN_EXE_ctf"))
        .args(["play", "--world", "01", "--games", "1", "--backend", "cpu"])
        .env("CTF_SIMD", "sse9")
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("CTF_SIMD") && err.contains("sse9"), "{err}");
    if let Some(missing) = SimdPath::ALL.into_iter().find(|p| !p.available()) {
        assert!(CpuBackend::with_path(None, missing).is_err());
        assert!(SimdPath::parse(missing.name()).unwrap_err().to_string().contains("not available"));
    }
}

/// One network evaluation by the lane kernel of type `V` (by the reference where `V` has one lane).
struct Eval<'a> {
    nets: &'a PackedNets,
    vals: [i32; NET_VALUES],
}

impl LaneWork for Eval<'_> {
    type Output = ((i32, i32, bool), [i32; NET_VALUES]);
    #[inline(always)]
    fn run<V: I32s>(mut self) -> Self::Output {
        let squash = &ctf_evo::fixed::tables().squash;
        let out = if V::N == 1 {
            ctf_evo::net::eval(self.nets, 0, &mut self.vals, squash)
        } else {
            ctf_evo::lanes::net::eval::<V>(self.nets, 0, &mut self.vals, squash)
        };
        (out, self.vals)
    }
}

#[test]
fn lane_networks_equal_the_reference() {
    let mut rng = Rng::new(3, 9);
    let (mut dense, mut sparse) = (0, 0);
    for (hidden, conns) in [(0, 2), (0, 40), (2, 300), (8, 1000), (30, 500), (256, 2048)] {
        let g = Genome::random(&mut rng, hidden, conns);
        let mut nets = PackedNets::default();
        nets.push(&g);
        dense += nets.lane_rows.iter().filter(|r| r.dense != NO_DENSE).count();
        sparse += nets.lane_rows.iter().filter(|r| r.dense == NO_DENSE).count();
        let mut vals = [0i32; NET_VALUES];
        for step in 0..30 {
            for v in &mut vals[..N_READINGS] {
                *v = rng.below(4097) as i32;
            }
            vals[ctf_evo::net::BIAS] = 4096;
            let want = Eval { nets: &nets, vals }.run::<Portable<1>>();
            for got in [
                Eval { nets: &nets, vals }.run::<Portable<4>>(),
                Eval { nets: &nets, vals }.run::<Portable<8>>(),
                Eval { nets: &nets, vals }.run::<Portable<16>>(),
                Eval { nets: &nets, vals }.run::<Portable<32>>(),
            ] {
                assert_eq!(want, got, "{conns} connections, step {step}");
            }
            for path in paths() {
                assert_eq!(
                    want,
                    dispatch(path, Eval { nets: &nets, vals }),
                    "{conns} connections, step {step}, {path}"
                );
            }
            vals = want.1;
        }
    }
    // both kinds of neuron were compared: with a dense row (16 or more input connections) and without
    assert!(dense >= 10 && sparse >= 100, "{dense} dense, {sparse} sparse neurons");
}
