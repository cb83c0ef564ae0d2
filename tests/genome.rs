//! Genomes: JSON round trip, every kind of bad file, CSR packing, and the evaluation order of docs/DESIGN.md, "Networks"
//! checked against a float reference written here.

use ctf_evo::config::NetConfig;
use ctf_evo::fixed::tables;
use ctf_evo::net::{self, Connection, Genome, GenomeError, PackedNets, BIAS, N_INPUTS};
use ctf_evo::rng::Rng;
use std::process::Command;

fn caps() -> NetConfig {
    NetConfig::default()
}

#[test]
fn json_round_trip_is_exact() {
    for seed in 0..50 {
        let mut rng = Rng::new(seed, 9);
        let g = Genome::random(&mut rng, (seed % 7) as usize, 10 + seed as usize * 3);
        let back = Genome::from_json(&g.to_json(), &caps()).unwrap();
        assert_eq!(g, back);
    }
}

fn file_with(hidden: usize, inputs: usize, outputs: usize, conns: &str) -> String {
    format!(
        r#"{{"format":"ctf-evo genome","version":1,"inputs":{inputs},"hidden":{hidden},"outputs":{outputs},"connections":[{conns}]}}"#
    )
}

#[test]
fn bad_genomes_are_refused_with_reasons() {
    let c = caps();
    let cases: Vec<(String, &str)> = vec![
        (file_with(1, 151, 2, r#"{"from":999,"to":152,"weight":1.0}"#), "unknown source node 999"),
        (file_with(1, 151, 2, r#"{"from":3,"to":20,"weight":1.0}"#), "not a hidden or output neuron"),
        (file_with(1, 151, 2, r#"{"from":3,"to":154,"weight":1.0}"#), "not a hidden or output neuron"),
        (file_with(1, 151, 2, r#"{"from":3,"to":152,"weight":8.5}"#), "outside [-8, 8]"),
        (file_with(1, 151, 2, r#"{"from":3,"to":152,"weight":-9}"#), "outside [-8, 8]"),
        (file_with(1, 150, 2, ""), "150 inputs"),
        (file_with(1, 151, 3, ""), "3 outputs"),
        (file_with(257, 151, 2, ""), "257 hidden neurons, at most 256"),
        (
            file_with(0, 151, 2, r#"{"from":3,"to":151,"weight":1},{"from":3,"to":151,"weight":2}"#),
            "duplicate connection 3 -> 151",
        ),
        (
            r#"{"format":"something else","version":1,"inputs":151,"hidden":0,"outputs":2,"connections":[]}"#.into(),
            "format",
        ),
        (
            r#"{"format":"ctf-evo genome","version":7,"inputs":151,"hidden":0,"outputs":2,"connections":[]}"#.into(),
            "version 7",
        ),
        ("{ not json".into(), "not a genome file"),
        (
            r#"{"format":"ctf-evo genome","version":1,"inputs":151,"hidden":0,"outputs":2,"connections":[],"extra":1}"#
                .into(),
            "unknown field",
        ),
    ];
    for (text, want) in cases {
        let e = Genome::from_json(&text, &c).expect_err(&text);
        assert!(e.to_string().contains(want), "{text}\n→ {e}\n(wanted {want:?})");
    }
    // over the connection cap
    let many: Vec<String> = (0..30).map(|i| format!(r#"{{"from":{i},"to":151,"weight":0.5}}"#)).collect();
    let small = NetConfig { max_hidden: 4, max_connections: 20 };
    let e = Genome::from_json(&file_with(0, 151, 2, &many.join(",")), &small).unwrap_err();
    assert!(matches!(e, GenomeError::TooManyConnections { count: 30, max: 20 }), "{e}");
}

#[test]
fn bad_genome_file_on_the_command_line_names_the_file() {
    let p = std::env::temp_dir().join(format!("ctf-bad-genome-{}.json", std::process::id()));
    std::fs::write(&p, file_with(1, 151, 2, r#"{"from":999,"to":152,"weight":1.0}"#)).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_ctf"))
        .args(["play", "--games", "1", "--backend", "cpu", "--red"])
        .arg(&p)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains(&p.display().to_string()) && stderr.contains("unknown source node 999"), "{stderr}");
    std::fs::remove_file(&p).ok();
}

#[test]
fn random_genomes_are_valid_and_sized() {
    for seed in 0..200 {
        let g = Genome::random_default(seed);
        g.validate(&caps()).unwrap();
        assert!(g.hidden <= 4);
        assert!((16..=24).contains(&g.connections.len()));
        // each output has a bias connection, so a random robot moves
        for o in 0..2 {
            assert!(g.connections.iter().any(|c| c.from == BIAS as u32 && c.to == (N_INPUTS + g.hidden + o) as u32));
        }
    }
    let mut rng = Rng::new(1, 1);
    let big = Genome::random(&mut rng, 256, 2048);
    big.validate(&caps()).unwrap();
    assert_eq!(big.connections.len(), 2048);
}

#[test]
fn csr_packing_groups_connections_by_target_in_order() {
    let mut rng = Rng::new(5, 5);
    let gs: Vec<Genome> = (0..20).map(|i| Genome::random(&mut rng, i % 6, 5 + 7 * i)).collect();
    let mut p = PackedNets::default();
    for (i, g) in gs.iter().enumerate() {
        assert_eq!(p.push(g), i as u32);
    }
    for (i, g) in gs.iter().enumerate() {
        let h = p.headers[i];
        assert_eq!(h.hidden as usize, g.hidden);
        let mut total = 0;
        for n in 0..g.hidden + 2 {
            let [a, b] = p.neurons[h.neuron_offset as usize + n];
            let packed: Vec<(u32, i32)> = p.conns[a as usize..b as usize].iter().map(|c| (c.src, c.weight)).collect();
            let want: Vec<(u32, i32)> =
                g.connections.iter().filter(|c| c.to as usize == N_INPUTS + n).map(|c| (c.from, c.weight)).collect();
            assert_eq!(packed, want, "genome {i} neuron {n}");
            total += packed.len();
        }
        assert_eq!(total, g.connections.len());
    }
}

/// Float reference of docs/DESIGN.md, "Networks", straight from the genome's connection list.
fn reference_step(g: &Genome, inputs: &[f64], state: &mut [f64]) -> (f64, f64, bool) {
    let mut vals: Vec<f64> = inputs.iter().copied().chain(state.iter().copied()).collect();
    let mut sat = false;
    for n in 0..g.hidden + 2 {
        let node = N_INPUTS + n;
        let sum: f64 = g
            .connections
            .iter()
            .filter(|c| c.to as usize == node)
            .map(|c| c.weight as f64 / 4096.0 * vals[c.from as usize])
            .sum();
        vals[node] = if n < g.hidden {
            sum.tanh()
        } else {
            sat |= sum.abs() > 1.0 + 1e-9;
            sum.clamp(-1.0, 1.0)
        };
    }
    state.copy_from_slice(&vals[N_INPUTS..]);
    (vals[N_INPUTS + g.hidden], vals[N_INPUTS + g.hidden + 1], sat)
}

#[test]
fn evaluation_follows_index_order_with_recurrence() {
    // h0 (151) = tanh(0.5 + 1.0·h0_prev + 0.75·left_prev); left (152) = h0_new; right (153) = 2·input 7
    let g = Genome {
        hidden: 1,
        connections: vec![
            Connection { from: BIAS as u32, to: 151, weight: 2048 },
            Connection { from: 151, to: 151, weight: 4096 },
            Connection { from: 152, to: 151, weight: 3072 },
            Connection { from: 151, to: 152, weight: 4096 },
            Connection { from: 7, to: 153, weight: 8192 },
        ],
    };
    let mut p = PackedNets::default();
    p.push(&g);
    let mut state = vec![0i32; 3];
    let mut fstate = vec![0.0f64; 3];
    for step in 0..30 {
        let mut vals = vec![0i32; N_INPUTS + 3];
        vals[BIAS] = 4096;
        vals[7] = if step % 2 == 0 { 1024 } else { 3072 }; // 0.25 / 0.75: right = 0.5 / 1.5 (saturates)
        vals[N_INPUTS..].copy_from_slice(&state);
        let (l, r, sat) = net::eval(&p, 0, &mut vals, &tables().squash);
        state.copy_from_slice(&vals[N_INPUTS..]);
        let mut inputs = vec![0.0; N_INPUTS];
        inputs[BIAS] = 1.0;
        inputs[7] = vals[7] as f64 / 4096.0;
        let (fl, fr, fsat) = reference_step(&g, &inputs, &mut fstate);
        assert!((l as f64 / 4096.0 - fl).abs() < 0.01, "step {step}: left {l} vs {fl}");
        assert!((r as f64 / 4096.0 - fr).abs() < 1e-9, "step {step}: right {r} vs {fr}");
        assert_eq!(sat, fsat, "step {step}");
        assert_eq!(sat, step % 2 == 1);
        // left equals this step's h0 exactly: an earlier neuron gives its new value
        assert_eq!(l, state[0]);
    }
}

#[test]
fn random_networks_track_the_float_reference() {
    let t = tables();
    let mut worst = 0.0f64;
    for seed in 0..100 {
        let mut rng = Rng::new(seed, 77);
        let mut g = Genome::random(&mut rng, 1 + (seed % 8) as usize, 40);
        for c in &mut g.connections {
            c.weight /= 4; // small weights keep the recurrent dynamics contractive, so errors do not grow
        }
        let mut p = PackedNets::default();
        p.push(&g);
        let s = g.hidden + 2;
        let mut state = vec![0i32; s];
        let mut fstate = vec![0.0f64; s];
        for _ in 0..40 {
            let mut vals = vec![0i32; N_INPUTS + s];
            let mut inputs = vec![0.0; N_INPUTS];
            for i in 0..150 {
                vals[i] = rng.below(4097) as i32;
                inputs[i] = vals[i] as f64 / 4096.0;
            }
            vals[BIAS] = 4096;
            inputs[BIAS] = 1.0;
            vals[N_INPUTS..].copy_from_slice(&state);
            let (l, r, _) = net::eval(&p, 0, &mut vals, &t.squash);
            state.copy_from_slice(&vals[N_INPUTS..]);
            let (fl, fr, _) = reference_step(&g, &inputs, &mut fstate);
            worst = worst.max((l as f64 / 4096.0 - fl).abs()).max((r as f64 / 4096.0 - fr).abs());
        }
    }
    assert!(worst < 0.03, "integer network drifted {worst} from the float reference");
}
