//! Sensing accuracy (docs/DESIGN.md, "Sensing"): the integer range finder against an exact f64 ray caster written here,
//! on random poses in every world, for every class. The f64 caster uses the same integer ray directions
//! (normalised), as the integer code must: rounding a direction to the table moves a ray sideways.

use ctf_evo::backend::{cpu::CpuBackend, Backend};
use ctf_evo::config::Config;
use ctf_evo::fixed::{pos_to_f64, tables, trig_index};
use ctf_evo::game::{Batch, Controller, GameSpec};
use ctf_evo::sense::{self, CircleRays, CLASSES, OPPONENT, OPPONENT_GOAL, OWN_GOAL, SECTORS, TEAMMATE, WALL};
use ctf_evo::world::{self, World};
use glam::DVec2;

/// Exact distance to the first wall cell (or border) along a unit ray from `o` along `d`, by slab
/// tests on every wall.
fn exact_wall(w: &World, o: DVec2, d: DVec2) -> f64 {
    let mut best = f64::INFINITY;
    let mut slab = |x0: f64, y0: f64, x1: f64, y1: f64| {
        let (mut tmin, mut tmax) = (f64::NEG_INFINITY, f64::INFINITY);
        for (o, d, lo, hi) in [(o.x, d.x, x0, x1), (o.y, d.y, y0, y1)] {
            if d.abs() < 1e-15 {
                if o < lo || o > hi {
                    return;
                }
            } else {
                let (a, b) = ((lo - o) / d, (hi - o) / d);
                tmin = tmin.max(a.min(b));
                tmax = tmax.min(a.max(b));
            }
        }
        if tmax >= tmin.max(0.0) {
            best = best.min(tmin.max(0.0));
        }
    };
    for y in 0..w.height {
        for x in 0..w.width {
            if w.cells[y * w.width + x] != 0 {
                slab(x as f64, y as f64, x as f64 + 1.0, y as f64 + 1.0);
            }
        }
    }
    let (fw, fh) = (w.width as f64, w.height as f64);
    slab(-10.0, -10.0, 0.0, fh + 10.0);
    slab(fw, -10.0, fw + 10.0, fh + 10.0);
    slab(-10.0, -10.0, fw + 10.0, 0.0);
    slab(-10.0, fh, fw + 10.0, fh + 10.0);
    best
}

/// Exact distance to the circle of centre `c` and radius `r` along a unit ray from `o` along `d`, with
/// the miss margin r - |perp| (negative: the ray passes outside).
fn exact_circle(o: DVec2, d: DVec2, c: DVec2, r: f64) -> Option<(f64, f64)> {
    let to = c - o;
    let b = to.dot(d);
    let perp = d.perp_dot(to);
    let margin = r - perp.abs();
    if b <= 0.0 {
        return None;
    }
    if margin < 0.0 {
        return Some((f64::INFINITY, margin));
    }
    Some((b - (r * r - perp * perp).sqrt(), margin))
}

#[test]
fn integer_sensing_matches_exact_f64_caster() {
    let cfg = Config::default();
    let p = cfg.step_params();
    let range = cfg.sense.range;
    let tol = 1.0 / 32.0;
    let t = tables();
    let mut worlds: Vec<World> = world::training_worlds();
    worlds.push(world::evaluation_world());
    let (mut compared, mut skipped, mut seen_per_class) = (0usize, 0usize, [0usize; CLASSES]);
    let mut max_err = 0.0f64;
    for (wi, w) in worlds.iter().enumerate() {
        let specs: Vec<GameSpec> = (0..40)
            .map(|i| GameSpec {
                world: 0,
                start_seed: 1000 * wi as u64 + i,
                red: Controller::Kb,
                green: Controller::Kb,
            })
            .collect();
        let mut batch = Batch::new(&cfg.validated().unwrap(), std::slice::from_ref(w), &specs).unwrap();
        let backend = CpuBackend::new(Some(1)).unwrap();
        for round in 0..3 {
            if round > 0 {
                backend.play_steps(&mut batch, 120).unwrap(); // poses near walls and robots, not only starts
            }
            let per = batch.robots_per_game();
            for (gi, g) in batch.games.iter().enumerate() {
                let robots = &batch.robots[gi * per..(gi + 1) * per];
                for me in 0..per {
                    let mut readings = vec![0i32; 150];
                    sense::sense(&p, &batch.worlds[0], &batch.cells, g, robots, me, &batch.ray_offsets, &mut readings);
                    let team = me / p.team_size as usize;
                    let o = DVec2::new(pos_to_f64(robots[me].x), pos_to_f64(robots[me].y));
                    // exact nearest distance per (class, sector), and whether any ray was a near-tie
                    let mut best = vec![f64::INFINITY; CLASSES * SECTORS];
                    let mut ambiguous = [false; CLASSES * SECTORS];
                    for (i, &off) in batch.ray_offsets.iter().enumerate() {
                        let k = trig_index(robots[me].heading + off);
                        let d = DVec2::new(t.cos[k] as f64, t.sin[k] as f64).normalize();
                        let s = i / p.rays_per_sector as usize;
                        let tw = exact_wall(w, o, d);
                        let twr = if tw < range { tw } else { f64::INFINITY };
                        // a ray grazing a wall corner: shifting it sideways by 0.002 units changes the answer
                        let side = d.perp() * 0.002;
                        let grazing = (exact_wall(w, o + side, d) - exact_wall(w, o - side, d)).abs() > tol;
                        if grazing || (tw - range).abs() < tol {
                            ambiguous[WALL * SECTORS + s] = true;
                        }
                        best[WALL * SECTORS + s] = best[WALL * SECTORS + s].min(twr);
                        let at = |x: i32, y: i32| DVec2::new(pos_to_f64(x), pos_to_f64(y));
                        let mut circles: Vec<(DVec2, f64, usize)> = Vec::new();
                        for (j, other) in robots.iter().enumerate() {
                            if j != me {
                                let class = if j / p.team_size as usize == team { TEAMMATE } else { OPPONENT };
                                circles.push((at(other.x, other.y), cfg.game.robot_radius, class));
                            }
                        }
                        circles.push((at(g.goal_x[team], g.goal_y[team]), cfg.game.goal_radius, OWN_GOAL));
                        circles.push((at(g.goal_x[1 - team], g.goal_y[1 - team]), cfg.game.goal_radius, OPPONENT_GOAL));
                        for (c, r, class) in circles {
                            if let Some((tc, margin)) = exact_circle(o, d, c, r) {
                                let slot = class * SECTORS + s;
                                // grazing rays, circles at the range limit or just behind a wall: either answer is right
                                if margin.abs() < 0.004
                                    || (tc.is_finite() && ((tc - tw).abs() < tol || (tc - range).abs() < tol))
                                {
                                    ambiguous[slot] = true;
                                }
                                if tc < tw && tc < range {
                                    best[slot] = best[slot].min(tc);
                                }
                            }
                        }
                    }
                    for slot in 0..CLASSES * SECTORS {
                        if ambiguous[slot] {
                            skipped += 1;
                            continue;
                        }
                        compared += 1;
                        let got = readings[slot];
                        let exact = best[slot];
                        assert_eq!(got > 0, exact.is_finite(), "world {} game {gi} robot {me} class {} sector {}: integer reading {got}, exact distance {exact}", w.name, sense::CLASS_NAMES[slot / SECTORS], slot % SECTORS);
                        if exact.is_finite() {
                            seen_per_class[slot / SECTORS] += 1;
                            let t_int = range - got as f64 / 4096.0 * range;
                            let err = (t_int - exact).abs();
                            max_err = max_err.max(err);
                            assert!(
                                err <= tol,
                                "world {} game {gi} robot {me} class {} sector {}: distance {t_int} vs exact {exact}",
                                w.name,
                                sense::CLASS_NAMES[slot / SECTORS],
                                slot % SECTORS
                            );
                        }
                    }
                }
            }
        }
    }
    eprintln!("compared {compared} readings, {skipped} near-ties skipped, max error {max_err:.5} units, hits per class {seen_per_class:?}");
    assert!(skipped * 200 < compared, "too many ambiguous readings: {skipped} of {compared}");
    for (c, &n) in seen_per_class.iter().enumerate() {
        assert!(n > 100, "class {} was seen only {n} times: the test does not exercise it", sense::CLASS_NAMES[c]);
    }
}

#[test]
fn march_is_exact_on_axis_rays() {
    // A 10×6 world with a wall column at x = 7: from (2.5, 3.5) facing +x the wall is 4.5 away.
    let text = "..........\n..........\n..........\n.......#..\n..........\n..........\n";
    let w = World::parse(text.as_bytes(), "t", "t").unwrap();
    let mut cells = Vec::new();
    let h = ctf_evo::game::pack_world(&w, &mut cells);
    let range = 12 * 1024;
    assert_eq!(sense::march(&cells, &h, 2 * 1024 + 512, 3 * 1024 + 512, 16384, 0, range), 4 * 1024 + 512);
    // facing -x: the border at x = 0 is 2.5 away
    assert_eq!(sense::march(&cells, &h, 2 * 1024 + 512, 3 * 1024 + 512, -16384, 0, range), 2 * 1024 + 512);
    // facing +y: border at y = 6, 2.5 away
    assert_eq!(sense::march(&cells, &h, 2 * 1024 + 512, 3 * 1024 + 512, 0, 16384, range), 2 * 1024 + 512);
    // beyond range: nothing
    assert_eq!(sense::march(&cells, &h, 2 * 1024 + 512, 3 * 1024 + 512, 16384, 0, 4 * 1024), 4 * 1024);
}

#[test]
fn culling_circle_tests_changes_no_reading() {
    // `sense` tests only the run of rays at each circle's bearing, the GPU the groups of rays in its
    // window; `CircleRays::All` tests every ray.
    let cfg = Config::default();
    let mut worlds: Vec<World> = world::training_worlds();
    worlds.push(world::evaluation_world());
    let mut hits = 0usize;
    for team_size in [1u32, 3, 8] {
        let mut cfg = cfg.clone();
        cfg.game.team_size = team_size;
        let p = cfg.step_params();
        let specs: Vec<GameSpec> = (0..80)
            .map(|i| GameSpec {
                world: i % worlds.len(),
                start_seed: 77 + i as u64,
                red: Controller::Kb,
                green: Controller::Kb,
            })
            .collect();
        let mut batch = Batch::new(&cfg.validated().unwrap(), &worlds, &specs).unwrap();
        let be = CpuBackend::new(None).unwrap();
        for _ in 0..6 {
            let per = batch.robots_per_game();
            for (gi, g) in batch.games.iter().enumerate() {
                let robots = &batch.robots[gi * per..(gi + 1) * per];
                for me in 0..per {
                    let (mut a, mut b, mut c) = (vec![0; 150], vec![0; 150], vec![0; 150]);
                    let wh = &batch.worlds[g.world as usize];
                    sense::sense_with(
                        &p,
                        wh,
                        &batch.cells,
                        g,
                        robots,
                        me,
                        &batch.ray_offsets,
                        &mut a,
                        CircleRays::Runs,
                    );
                    sense::sense_with(&p, wh, &batch.cells, g, robots, me, &batch.ray_offsets, &mut b, CircleRays::All);
                    sense::sense_with(
                        &p,
                        wh,
                        &batch.cells,
                        g,
                        robots,
                        me,
                        &batch.ray_offsets,
                        &mut c,
                        CircleRays::Windows,
                    );
                    assert_eq!(a, b, "team size {team_size} game {gi} robot {me}: runs against all rays");
                    assert_eq!(c, b, "team size {team_size} game {gi} robot {me}: windows against all rays");
                    hits += a[SECTORS..].iter().filter(|&&v| v > 0).count();
                }
            }
            be.play_steps(&mut batch, 60).unwrap();
        }
    }
    assert!(hits > 10_000, "only {hits} circle readings: the test does not exercise culling");
}

#[test]
fn approx_atan2_is_within_a_third_of_a_degree() {
    for i in 0..3600 {
        let a = i as f64 / 10.0f64;
        let (x, y) = ((a.to_radians().cos() * 9000.0).round() as i32, (a.to_radians().sin() * 9000.0).round() as i32);
        let got = sense::approx_atan2(y, x) as f64 * 360.0 / 65536.0;
        let diff = ((got - a + 540.0) % 360.0) - 180.0;
        assert!(diff.abs() < 0.33, "atan2 at {a}°: {got}");
    }
}

#[test]
fn every_ray_that_meets_a_circle_is_in_its_window() {
    // Circles of every radius at every bearing, near (down to touching) and far (up to the longest
    // range), for every ray count: every ray `circle_hit` meets lies in `ray_window`, and so in a group
    // of `group_window`. A third of the circles have an edge within 40 units (0.2°) of a ray.
    let t = tables();
    let mut rng = ctf_evo::rng::Rng::new(5, 9);
    let (mut hits, mut far, mut far_groups) = (0u64, 0u64, 0u64);
    let mut closest = f32::MAX;
    for n in [30u32, 60, 90, 120] {
        let offsets = ctf_evo::game::ray_offsets(n);
        for case in 0..90_000 {
            let heading = rng.below(65536) as i32 - 32768;
            let (hc, hs) = (t.cos[trig_index(heading)], t.sin[trig_index(heading)]);
            let r = 102 + rng.below(401) as i32;
            // half the cases within 2 units of touching, the rest out to 30 units and beyond
            let d = r as f64 + if case % 2 == 0 { rng.below(2048) as f64 } else { rng.below(31 * 1024) as f64 };
            let rel = match case % 3 {
                // an edge of the circle near a ray
                0 => {
                    let edge = (r as f64 / d).min(1.0).asin() * 32768.0 / std::f64::consts::PI;
                    let side = if rng.below(2) == 0 { edge } else { -edge };
                    offsets[rng.below(n as u64) as usize] as f64 + side + rng.below(81) as f64 - 40.0
                }
                // near the edges of the field of view
                1 => (if rng.below(2) == 0 { 16384.0 } else { -16384.0 }) + rng.below(4096) as f64 - 2048.0,
                _ => rng.below(65536) as f64 - 32768.0,
            };
            let th = (heading as f64 + rel) * std::f64::consts::PI / 32768.0;
            let (wx, wy) = ((d * th.cos()).round() as i32, (d * th.sin()).round() as i32);
            let rays = sense::ray_window(wx, wy, r, hc, hs, n);
            let groups = sense::group_window(wx, wy, r, hc, hs, n);
            for (i, &o) in offsets.iter().enumerate() {
                let k = trig_index(heading + o);
                if sense::circle_hit(wx, wy, r, t.cos[k], t.sin[k]).is_some() {
                    hits += 1;
                    if let Some((lo, hi)) = rays {
                        assert!(lo <= i as f32 && i as f32 <= hi, "{n} rays, circle ({wx}, {wy}) r {r}, heading {heading}: ray {i} meets it, window {lo}..{hi}");
                        // how near the window's edge a ray that meets the circle came, in binary units
                        closest = closest.min((i as f32 - lo).min(hi - i as f32) * 32768.0 / n as f32);
                    }
                    assert!(
                        groups >> (i / 4) & 1 == 1,
                        "{n} rays, circle ({wx}, {wy}) r {r}: ray {i} meets it, groups {groups:#b}"
                    );
                }
            }
            if n == 60 && d >= 4096.0 && groups != 0 {
                far += 1;
                far_groups += groups.count_ones() as u64;
            }
        }
    }
    assert!(hits > 100_000, "only {hits} hits: the test does not exercise the windows");
    // the windows are narrow: a circle 4 units away or more meets at most 3 rays of 60, in one or two
    // groups of four
    let mean = far_groups as f64 / far as f64;
    println!("{hits} hits; far windows span {mean:.2} groups; closest hit {closest:.1} units inside a window");
    assert!(mean < 1.6, "far windows span {mean:.2} groups of 15");
}
