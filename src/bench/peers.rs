//! The peers' workloads (neat-python's networks, parry2d's ray casts; the files in `benches/peers/`,
//! [`PEERS_DIR`]) run by ctf-evo on one thread, for side-by-side ratios: `ctf bench --peers` (the
//! build users run, which also runs the peers and prints the ratios) and `cargo bench --bench peers`
//! (the test build, its arithmetic checked). The networks
//! (50, 200 and 1,000 connections) are evaluated by `net::eval`; the rays (24 × 18 mazes open, rooms
//! and maze; 20,000 seeded poses in free cells, 60 rays over 180°, range 12) walked by the scalar
//! reference (`sense::march`) and by each SIMD path's lane walk (`lanes::sense::march_blocks`),
//! which must give the same distances. Each figure is the best of 5 repeats.
//!
//! A neat-python network becomes a genome so: input -k is node k-1, outputs 0
//! and 1 the motors, hidden h >= 2 node 151 + (h - 2), each bias a connection from the bias node
//! (150, which is also input -151: a bias then joins that input's connection). Weights are rounded to
//! Q12; ctf-evo's squash is not neat-python's tanh(2.5·z), which changes no cost.

use crate::config::Config;
use crate::fixed::{tables, trig_index, VAL_ONE};
use crate::game::{Batch, Controller, GameSpec};
use crate::lanes::vector::I32s;
use crate::lanes::{dispatch, LaneTables, LaneWork, SimdPath};
use crate::net::{self, Connection, Genome, PackedNets, N_INPUTS};
use crate::world::World;
use anyhow::{anyhow, Context, Result};
use std::hint::black_box;
use std::time::Instant;

/// The peers' folder of this source tree: `nets/net-{50,200,1000}.json` (neat-python's networks),
/// `mazes/{open,rooms,maze}.txt`, and the two peers' own programs (`neat-python/`, `parry2d/`).
pub const PEERS_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/peers");

/// One measured figure: `NAME: VALUE UNIT`, as the peers print theirs.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Figure {
    /// The workload as the peers name it: "50 connections" (a network) or "open" (a maze).
    pub workload: String,
    pub name: String,
    pub value: f64,
    pub unit: &'static str,
}

/// Every figure: `nets` are (connections, neat-python file text), `mazes` (name, file, text);
/// `poses` per maze (20,000 in the peers' benchmark).
pub fn run(nets: &[(u32, String)], mazes: &[(String, String, Vec<u8>)], poses: usize) -> anyhow::Result<Vec<Figure>> {
    let mut out = Vec::new();
    for (n, text) in nets {
        let g = genome(text).map_err(|e| anyhow::anyhow!("network of {n} connections: {e}"))?;
        let name = format!("network {n} connections ({} with biases, {} hidden)", g.connections.len(), g.hidden);
        let (rate, want) = networks(&g, 400_000, SimdPath::Scalar);
        let workload = format!("{n} connections");
        let figure = |name: String, rate: f64| Figure {
            workload: workload.clone(),
            name,
            value: rate / 1e6,
            unit: "M activations/s",
        };
        out.push(figure(format!("{name}, scalar"), rate));
        for path in SimdPath::available_paths().into_iter().filter(|&p| p != SimdPath::Scalar) {
            let (rate, sum) = networks(&g, 400_000, path);
            anyhow::ensure!(sum == want, "{name}: the {path} network's outputs differ from the reference");
            out.push(figure(format!("{name}, {path}"), rate));
        }
    }
    for (name, file, text) in mazes {
        let (b, poses) = maze(text, file, poses)?;
        let (rate, want) = rays_scalar(&b, &poses);
        let mean = want as f64 / (poses.len() * b.ray_offsets.len()) as f64 / 1024.0;
        let figure = |label: String, rate: f64| Figure {
            workload: name.clone(),
            name: label,
            value: rate / 1e6,
            unit: "M rays/s",
        };
        out.push(figure(format!("wall rays {name} (mean hit {mean:.2} units), scalar"), rate));
        for path in SimdPath::available_paths().into_iter().filter(|&p| p != SimdPath::Scalar) {
            let (rate, sum) = rays_lanes(&b, &poses, path);
            anyhow::ensure!(sum == want, "wall rays {name}: the {path} walk differs from the reference");
            out.push(figure(format!("wall rays {name}, {path}"), rate));
        }
    }
    Ok(out)
}

/// [`run`] on the files of a peers' folder ([`PEERS_DIR`]), 20,000 poses per maze.
pub fn read_and_run(dir: &std::path::Path) -> anyhow::Result<Vec<Figure>> {
    use anyhow::Context;
    let read = |p: std::path::PathBuf| std::fs::read(&p).with_context(|| format!("{}", p.display()));
    let mut nets = Vec::new();
    for n in [50, 200, 1000] {
        let p = dir.join(format!("nets/net-{n}.json"));
        nets.push((n, String::from_utf8(read(p.clone())?).with_context(|| format!("{}: not UTF-8", p.display()))?));
    }
    let mut mazes = Vec::new();
    for m in ["open", "rooms", "maze"] {
        let p = dir.join(format!("mazes/{m}.txt"));
        mazes.push((m.to_string(), p.display().to_string(), read(p)?));
    }
    run(&nets, &mazes, 20_000)
}

/// A neat-python network file (benches/peers/nets) as a genome.
pub fn genome(text: &str) -> Result<Genome> {
    let v: serde_json::Value = serde_json::from_str(text).map_err(|e| anyhow!("not JSON: {e}"))?;
    let field = |k: &str| v[k].as_array().ok_or_else(|| anyhow!("no {k:?} list"));
    let hidden = field("hidden")?.len();
    let node = |k: i64| -> u32 {
        match k {
            k if k < 0 => (-k - 1) as u32,
            0 | 1 => (N_INPUTS + hidden) as u32 + k as u32,
            h => (N_INPUTS as i64 + h - 2) as u32,
        }
    };
    let q12 = |w: f64| ((w * VAL_ONE as f64).round() as i32).clamp(-net::MAX_WEIGHT_Q, net::MAX_WEIGHT_Q);
    let bad = |what: &str| anyhow!("a connection without {what}");
    let mut connections = Vec::new();
    for c in field("connections")?.iter().filter(|c| c["enabled"].as_bool().unwrap_or(true)) {
        connections.push(Connection {
            from: node(c["in"].as_i64().ok_or_else(|| bad("in"))?),
            to: node(c["out"].as_i64().ok_or_else(|| bad("out"))?),
            weight: q12(c["weight"].as_f64().ok_or_else(|| bad("weight"))?),
        });
    }
    // input -151 is node 150, the bias node too: a bias joins such a connection's weight
    for (k, n) in v["nodes"].as_object().context("no \"nodes\" object")? {
        let key = k.parse().map_err(|_| anyhow!("node key {k:?} is not a number"))?;
        let (to, bias) = (node(key), q12(n["bias"].as_f64().ok_or_else(|| anyhow!("node {k} has no bias"))?));
        match connections.iter_mut().find(|c| c.from == net::BIAS as u32 && c.to == to) {
            Some(c) => c.weight = (c.weight + bias).clamp(-net::MAX_WEIGHT_Q, net::MAX_WEIGHT_Q),
            None => connections.push(Connection { from: net::BIAS as u32, to, weight: bias }),
        }
    }
    let g = Genome { hidden, connections };
    g.validate(&net::NetConfig::default())?;
    Ok(g)
}

/// Network evaluations per second of `g`, inputs changing every call (so nothing is hoisted).
/// `n` evaluations of one network, compiled for the path `dispatch` gives (the reference on the
/// scalar path); returns a checksum of every output.
struct NetRuns<'a> {
    nets: &'a PackedNets,
    n: u32,
}

impl LaneWork for NetRuns<'_> {
    type Output = i64;
    #[inline(always)]
    fn run<V: I32s>(self) -> i64 {
        let squash = &tables().squash;
        let mut vals = [0i32; net::NET_VALUES];
        for (i, v) in vals[..N_INPUTS].iter_mut().enumerate() {
            *v = ((i * 2654435761) % 4097) as i32;
        }
        let mut sum = 0i64;
        for i in 0..self.n {
            vals[(i % 150) as usize] = (i % 4097) as i32;
            let (l, r, _) = if V::N == 1 {
                net::eval(self.nets, 0, black_box(&mut vals), squash)
            } else {
                crate::lanes::net::eval::<V>(self.nets, 0, black_box(&mut vals), squash)
            };
            sum += (l as i64) << 16 ^ r as i64;
        }
        sum
    }
}

/// Evaluations of `g` per second on `path` (inputs changing every call, so nothing is hoisted), and
/// the outputs' checksum.
pub fn networks(g: &Genome, n: u32, path: SimdPath) -> (f64, i64) {
    let mut nets = PackedNets::default();
    nets.push(g);
    let (mut best, mut sum) = (f64::MAX, 0);
    for _ in 0..5 {
        let t = Instant::now();
        sum = dispatch(path, NetRuns { nets: &nets, n });
        best = best.min(t.elapsed().as_secs_f64());
    }
    (n as f64 / best, sum)
}

/// A robot's pose for the ray benchmark: (x, y) Q10, heading in binary angle units.
pub type Pose = (i32, i32, i32);

/// A peers' maze (`file` names it in errors) and `poses` seeded poses in its free cells.
pub fn maze(text: &[u8], file: &str, poses: usize) -> anyhow::Result<(Batch, Vec<Pose>)> {
    let w = World::parse(text, file, "peer")?;
    let mut rng = crate::rng::Rng::new(0x5EED, 1);
    let free: Vec<(usize, usize)> = w.free_cells().collect();
    let pose = |rng: &mut crate::rng::Rng| {
        let (cx, cy) = free[rng.below(free.len() as u64) as usize];
        let at = |c: usize, rng: &mut crate::rng::Rng| ((c as f64 + 0.2 + 0.6 * rng.range(0.0, 1.0)) * 1024.0) as i32;
        (at(cx, rng), at(cy, rng), rng.below(65536) as i32)
    };
    let poses = (0..poses).map(|_| pose(&mut rng)).collect();
    let spec = GameSpec { world: 0, start_seed: 1, red: Controller::Kb, green: Controller::Idle };
    Ok((Batch::new(&Config::default().validated()?, &[w], &[spec])?, poses))
}

/// Wall rays per second of the reference walk.
pub fn rays_scalar(b: &Batch, poses: &[Pose]) -> (f64, i64) {
    let (t, p, offsets) = (tables(), &b.params, &b.ray_offsets);
    let mut best = f64::MAX;
    let mut sum = 0i64;
    for _ in 0..5 {
        sum = 0;
        let start = Instant::now();
        for &(x, y, h) in poses {
            for &o in offsets {
                let k = trig_index(h + o);
                sum += crate::sense::march(&b.cells, &b.worlds[0], x, y, t.cos[k], t.sin[k], p.range) as i64;
            }
        }
        best = best.min(start.elapsed().as_secs_f64());
    }
    ((poses.len() * offsets.len()) as f64 / best, sum)
}

/// The lane walk over every pose's fan, chunk by chunk, compiled for the path `dispatch` gives.
struct LaneRays<'a> {
    b: &'a Batch,
    lt: &'a LaneTables,
    poses: &'a [Pose],
}

impl LaneWork for LaneRays<'_> {
    type Output = i64;
    #[inline(always)]
    fn run<V: I32s>(self) -> i64 {
        // the walk's own lane type, as the sensing runs it
        self.walk::<V::Walk>()
    }
}

impl LaneRays<'_> {
    #[inline(always)]
    fn walk<V: I32s>(self) -> i64 {
        let (t, p) = (tables(), &self.b.params);
        let words: &[i32] = bytemuck::cast_slice(&self.lt.words);
        let n = p.n_rays as usize;
        let mut sum = 0i64;
        let mut out = [0i32; 128];
        for &(x, y, h) in self.poses {
            for c in 0..n.div_ceil(V::N) {
                let slots = c * V::N..c * V::N + V::N;
                let mut k = [0i32; 128];
                for (s, &o) in k[slots.clone()].iter_mut().zip(&self.lt.ray_slots[slots.clone()]) {
                    *s = trig_index(h + o) as i32;
                }
                let k = V::load(&k[slots.clone()]);
                let (dx, dy) = (V::gather(&t.cos, k), V::gather(&t.sin, k));
                let d = crate::lanes::sense::march_blocks(words, &self.lt.worlds[0], x, y, dx, dy, p.range);
                d.store(&mut out[slots]);
            }
            sum += out[..n].iter().map(|&d| d as i64).sum::<i64>();
        }
        sum
    }
}

pub fn rays_lanes(b: &Batch, poses: &[Pose], path: SimdPath) -> (f64, i64) {
    let lt = LaneTables::of(b);
    let mut best = f64::MAX;
    let mut sum = 0;
    for _ in 0..5 {
        let start = Instant::now();
        sum = dispatch(path, LaneRays { b, lt: &lt, poses });
        best = best.min(start.elapsed().as_secs_f64());
    }
    ((poses.len() * b.ray_offsets.len()) as f64 / best, sum)
}

#[cfg(test)]
mod tests {
    use super::*;

    const NET: &str = r#"{"hidden": [2], "nodes": {"0": {"bias": 0.5}, "1": {"bias": -0.25}, "2": {"bias": 0.0}},
        "connections": [{"in": -1, "out": 2, "weight": 1.5, "enabled": true},
                        {"in": 2, "out": 0, "weight": -2.0, "enabled": true},
                        {"in": -151, "out": 1, "weight": 0.25, "enabled": true},
                        {"in": -3, "out": 1, "weight": 9.0, "enabled": false}]}"#;

    #[test]
    fn a_neat_python_network_converts_as_the_peers_readme_says() {
        let g = genome(NET).unwrap();
        assert_eq!(g.hidden, 1);
        let c = |from: u32, to: u32| g.connections.iter().find(|c| c.from == from && c.to == to).map(|c| c.weight);
        // input -1 is node 0, hidden 2 is node 151, outputs 0 and 1 are nodes 152 and 153
        assert_eq!(c(0, 151), Some(6144));
        assert_eq!(c(151, 152), Some(-8192));
        // input -151 is the bias node: output 1's bias joins it; the disabled connection is left out
        assert_eq!(c(150, 153), Some(1024 - 1024));
        assert_eq!(c(150, 152), Some(2048));
        assert_eq!(c(2, 153), None);
        assert_eq!(g.connections.len(), 5);
        assert!(genome("{}").unwrap_err().to_string().contains("hidden"));
        assert!(genome(r#"{"hidden": [], "nodes": {}, "connections": [{"in": 1}]}"#)
            .unwrap_err()
            .to_string()
            .contains("out"));
    }

    #[test]
    fn the_peer_figures_come_with_every_path_equal_to_the_reference() {
        let maze = b"..#.....\n..#..#..\n.....#..\n........\n.##..##.\n........\n".to_vec();
        let figures = run(&[(5, NET.into())], &[("tiny".into(), "tiny.txt".into(), maze)], 50).unwrap();
        assert_eq!(figures.len(), 2 * SimdPath::available_paths().len());
        assert!(figures.iter().all(|f| f.value > 0.0 && f.value.is_finite()), "{figures:?}");
        assert!(run(&[], &[("bad".into(), "bad.txt".into(), b"..x\n".to_vec())], 5)
            .unwrap_err()
            .to_string()
            .contains("bad.txt"));
    }
}
