//! parry2d's side of `ctf bench --peers`: the ray casts of ctf-evo's range finder done the way a user
//! of parry2d would, against the peer mazes (../mazes/*.txt: `#` a wall cell, `.` free, 1 unit a
//! cell, the border walled). The walls are one `Compound` of unit `Cuboid`s (parry's bounding-volume
//! tree inside it finds the cells a ray may meet), the border a ring of cells around the maze. From
//! `--poses` seeded poses in free cells (20,000), each casts ctf-evo's fan of 60 rays over the 180°
//! ahead with a range of 12 units, solid, for the first wall hit. The rays are made before the
//! clock starts; each maze is timed in `--rounds` rounds (5) and the best printed:
//!
//!     parry2d rays/s (MAZE): RATE

use parry2d::math::{Pose, Vector};
use parry2d::query::{Ray, RayCast};
use parry2d::shape::{Compound, SharedShape};
use std::hint::black_box;
use std::time::Instant;

const RAYS: usize = 60;
const RANGE: f32 = 12.0;

/// A 64-bit linear congruential generator (Knuth's MMIX constants): the poses, the same every run.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        self.0 >> 11
    }
    /// Uniform in [0, 1).
    fn unit(&mut self) -> f32 {
        (self.next() >> 29) as f32 / (1u64 << 24) as f32
    }
}

/// The wall cells of a maze, its border ring included, and its free cells.
fn read_maze(text: &str) -> (Vec<(i32, i32)>, Vec<(i32, i32)>) {
    let rows: Vec<&str> = text.lines().filter(|l| !l.starts_with(';') && !l.trim().is_empty()).collect();
    let (h, w) = (rows.len() as i32, rows.iter().map(|r| r.len()).max().unwrap_or(0) as i32);
    let (mut walls, mut free) = (Vec::new(), Vec::new());
    for y in -1..=h {
        for x in -1..=w {
            let cell = rows.get(y as usize).and_then(|r| r.as_bytes().get(x as usize));
            match cell {
                Some(b'.') if x >= 0 && y >= 0 => free.push((x, y)),
                _ => walls.push((x, y)),
            }
        }
    }
    (walls, free)
}

/// The fan of every pose: `poses` robots in free cells (anywhere but the outer 0.35 of a cell, where
/// a robot's body would overlap the wall), headings uniform; ray i at (i + ½)·180°/60 − 90°.
fn fans(free: &[(i32, i32)], poses: usize, seed: u64) -> Vec<Ray> {
    let mut rng = Lcg(seed);
    let mut rays = Vec::with_capacity(poses * RAYS);
    for _ in 0..poses {
        let (cx, cy) = free[(rng.next() % free.len() as u64) as usize];
        let at = Vector::new(cx as f32 + 0.35 + 0.3 * rng.unit(), cy as f32 + 0.35 + 0.3 * rng.unit());
        let heading = std::f32::consts::TAU * rng.unit();
        for i in 0..RAYS {
            let a = heading + ((i as f32 + 0.5) / RAYS as f32 - 0.5) * std::f32::consts::PI;
            rays.push(Ray::new(at, Vector::new(a.cos(), a.sin())));
        }
    }
    rays
}

fn main() {
    let mut args = std::env::args().skip(1);
    let (mut poses, mut rounds) = (20_000usize, 5usize);
    let mut mazes = Vec::new();
    while let Some(a) = args.next() {
        let mut number = |what: &str| -> usize {
            args.next().and_then(|v| v.parse().ok()).unwrap_or_else(|| {
                eprintln!("{what} needs a number");
                std::process::exit(2)
            })
        };
        match a.as_str() {
            "--poses" => poses = number("--poses"),
            "--rounds" => rounds = number("--rounds").max(1),
            _ => mazes.push(a),
        }
    }
    if mazes.is_empty() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../mazes");
        mazes = ["open", "rooms", "maze"].map(|m| format!("{dir}/{m}.txt")).to_vec();
    }
    println!("# parry2d 0.31.1, {poses} poses of {RAYS} rays a maze, range {RANGE}, best of {rounds} rounds");
    for path in mazes {
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| {
            eprintln!("{path}: {e}");
            std::process::exit(1)
        });
        let (walls, free) = read_maze(&text);
        if free.is_empty() {
            eprintln!("{path}: no free cell");
            std::process::exit(1);
        }
        let cell = SharedShape::cuboid(0.5, 0.5);
        let parts = walls.iter().map(|&(x, y)| (Pose::translation(x as f32 + 0.5, y as f32 + 0.5), cell.clone()));
        let compound = Compound::new(parts.collect());
        let rays = fans(&free, poses, 0x5045_4552);
        let mut best = 0f64;
        let mut hits = 0f64;
        for _ in 0..rounds {
            let t0 = Instant::now();
            let mut sum = 0f32;
            for r in &rays {
                sum += compound.cast_ray(&Pose::IDENTITY, black_box(r), RANGE, true).unwrap_or(RANGE);
            }
            let rate = rays.len() as f64 / t0.elapsed().as_secs_f64();
            best = best.max(rate);
            hits = black_box(sum) as f64 / rays.len() as f64;
        }
        let name = std::path::Path::new(&path).file_stem().map_or(path.clone(), |s| s.to_string_lossy().into_owned());
        println!("# {name}: mean distance {hits:.2} units");
        println!("parry2d rays/s ({name}): {best:.0}");
    }
}
