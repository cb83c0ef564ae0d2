//! The role input (src/net.rs `role_value`): its values by rank, its node after the outputs in genome
//! files (version 2), its effect in a game (teammates of one network driving differently), and the role
//! mutation of src/evolve/mirror.rs.

use ctf_evo::backend::{cpu::CpuBackend, Backend};
use ctf_evo::config::{Config, NetConfig, NetworkKind};
use ctf_evo::evolve::{mirror, mutate};
use ctf_evo::game::{Batch, Controller, GameSpec};
use ctf_evo::net::{role_value, Connection, Genome, BIAS, N_INPUTS, ROLE_VALUES};
use ctf_evo::rng::Rng;
use ctf_evo::world;
use std::sync::Arc;

#[test]
fn role_values_run_evenly_from_minus_one_to_one() {
    assert_eq!(role_value(0, 1), 0, "a robot alone has no role");
    assert_eq!([0, 1, 2].map(|r| role_value(r, 3)), [-4096, 0, 4096]);
    assert_eq!([0, 1].map(|r| role_value(r, 2)), [-4096, 4096]);
    // thirds truncate toward zero, as WGSL's integer division does
    assert_eq!([0, 1, 2, 3].map(|r| role_value(r, 4)), [-4096, -1365, 1365, 4096]);
    for k in 2..=8u32 {
        let v: Vec<i32> = (0..k).map(|r| role_value(r, k)).collect();
        assert!(v.windows(2).all(|w| w[0] < w[1]), "team of {k}: {v:?}");
        assert!((0..k as usize).all(|r| v[r] == -v[k as usize - 1 - r]), "team of {k}: {v:?}");
        assert_eq!((v[0], v[k as usize - 1]), (-4096, 4096));
        assert_eq!(&ROLE_VALUES[k as usize][..k as usize], &v[..], "the step's table, teams of {k}");
    }
}

/// Bias 0.5 to both motors, and the role input to them with weights `left`, `right` (Q12).
fn role_net(left: i32, right: i32) -> Genome {
    let mut connections = vec![
        Connection { from: BIAS as u32, to: N_INPUTS as u32, weight: 2048 },
        Connection { from: BIAS as u32, to: N_INPUTS as u32 + 1, weight: 2048 },
    ];
    let role = N_INPUTS as u32 + 2;
    for (to, weight) in [(N_INPUTS as u32, left), (N_INPUTS as u32 + 1, right)] {
        if weight != 0 {
            connections.push(Connection { from: role, to, weight });
        }
    }
    Genome { hidden: 0, connections }
}

#[test]
fn genome_files_carry_the_role_input_as_version_2() {
    let caps = NetConfig::default();
    let plain = role_net(0, 0);
    assert!(!plain.uses_role() && plain.to_json().contains("\"version\": 1"), "no role: the old format");
    let g = role_net(2048, -2048);
    assert_eq!(g.role(), 153);
    assert!(g.uses_role());
    let text = g.to_json();
    assert!(text.contains("\"version\": 2"), "{text}");
    assert_eq!(Genome::from_json(&text, &caps).unwrap(), g);
    // a version 1 file has no role input, and nothing beyond it is a source
    let old = text.replace("\"version\": 2", "\"version\": 1");
    let e = Genome::from_json(&old, &caps).unwrap_err().to_string();
    assert!(e.contains("unknown source node 153"), "{e}");
    let beyond = text.replace("\"from\": 153", "\"from\": 154");
    let e = Genome::from_json(&beyond, &caps).unwrap_err().to_string();
    assert!(e.contains("unknown source node 154"), "{e}");
    let e = Genome::from_json(&text.replace("\"version\": 2", "\"version\": 3"), &caps).unwrap_err().to_string();
    assert!(e.contains("version 3 is not supported"), "{e}");
}

/// Three robots a team in the open arena, red played by `red`, green idle: after 10 steps each red
/// robot's displacement (Q16) and heading change.
fn red_moves(red: Genome) -> Vec<(i64, i32)> {
    let mut cfg = Config::default();
    cfg.game.team_size = 3;
    cfg.game.max_steps = 10;
    let worlds = [world::training_worlds().remove(0)];
    let specs = [GameSpec { world: 0, start_seed: 5, red: Controller::Net(Arc::new(red)), green: Controller::Idle }];
    let mut batch = Batch::new(&cfg.validated().unwrap(), &worlds, &specs).unwrap();
    let before = batch.robots.clone();
    CpuBackend::new(Some(1)).unwrap().play_steps(&mut batch, 10).unwrap();
    (0..3)
        .map(|i| {
            let (a, b) = (before[i], batch.robots[i]);
            let d = ((b.x - a.x) as i64).abs() + ((b.y - a.y) as i64).abs();
            (d, ((b.heading - a.heading) as i16) as i32)
        })
        .collect()
}

#[test]
fn one_network_drives_teammates_differently_through_the_role_input() {
    // without the role all three drive at 0.5; with role → both motors at 0.5, rank 0 (role −1) stands
    // and rank 2 drives at full speed
    let same = red_moves(role_net(0, 0));
    assert!(same.iter().all(|&(d, _)| d > 0), "{same:?}");
    let speed = red_moves(role_net(2048, 2048));
    assert_eq!(speed[0], (0, 0), "rank 0 stands still: {speed:?}");
    assert!(speed[1].0 > 0 && speed[2].0 > speed[1].0, "rank 2 goes furthest: {speed:?}");
    // opposite weights and no bias: ranks 0 and 2 turn on the spot to opposite sides, rank 1 stands
    let mut turn = role_net(2048, -2048);
    turn.connections.retain(|c| c.from != BIAS as u32);
    let t = red_moves(turn);
    assert_eq!(t[1], (0, 0), "{t:?}");
    assert!(t[0].1 != 0 && t[0].1.signum() == -t[2].1.signum(), "{t:?}");
    assert!((t[0].1 + t[2].1).abs() <= 10, "mirror-image turns: {t:?}");
}

#[test]
fn role_mutations_keep_the_mirror_structure_and_follow_the_node_numbers() {
    let caps = NetConfig::default();
    for seed in 0..40 {
        let mut rng = Rng::new(seed, 21);
        let mut g = Genome { hidden: 0, connections: Vec::new() };
        for _ in 0..8 {
            mutate::perturb_sectors(&mut g, &mut rng, 0.5, &caps);
            mirror::perturb_hidden(&mut g, &mut rng, 0.5, NetworkKind::Recurrent, &caps);
            mirror::perturb_role(&mut g, &mut rng, 0.5, &caps);
        }
        g.validate(&caps).unwrap();
        assert!(g.uses_role(), "seed {seed}");
        assert!(mirror::is_mirrored(&g), "seed {seed}");
        // every role connection goes to a motor or a hidden neuron, its mirror target too
        let role = g.role();
        let from_role: Vec<&Connection> = g.connections.iter().filter(|c| c.from == role).collect();
        assert!(from_role.len().is_multiple_of(2) && from_role.iter().all(|c| c.to >= N_INPUTS as u32), "seed {seed}");
        // a new hidden pair moves the role input with the outputs, weights kept
        let before: Vec<i32> = from_role.iter().map(|c| c.weight).collect();
        let mut h = g.clone();
        if mirror::add_pair(&mut h, &mut rng, 0.5, NetworkKind::Hidden, &caps) {
            let after: Vec<i32> = h.connections.iter().filter(|c| c.from == h.role()).map(|c| c.weight).collect();
            assert_eq!(before, after, "seed {seed}");
            assert_eq!(h.role(), role + 2);
        }
    }
}

#[test]
fn a_role_mutation_adds_a_symmetric_or_an_antisymmetric_pair() {
    let caps = NetConfig::default();
    let (mut same, mut opposite) = (0, 0);
    for seed in 0..200 {
        let mut g = Genome { hidden: 0, connections: Vec::new() };
        mirror::perturb_role(&mut g, &mut Rng::new(seed, 4), 0.5, &caps);
        match g.connections.as_slice() {
            [] => {} // a weight that rounded to 0
            [a, b] => {
                assert_eq!((a.from, b.from), (153, 153));
                assert_eq!((a.to, b.to), (151, 152), "the motors, left first");
                if a.weight == b.weight {
                    same += 1;
                } else {
                    assert_eq!(a.weight, -b.weight);
                    opposite += 1;
                }
            }
            other => panic!("seed {seed}: {other:?}"),
        }
    }
    assert!(same > 70 && opposite > 70, "both kinds: {same} same, {opposite} opposite");
}
