//! The GPU backend against the CPU reference (docs/NUMERICS.md): the same batches, identical results
//! bit for bit, after every step and at the end, in every layout and sensor setting; faults and
//! splits. Without an adapter these tests skip loudly; with `CTF_REQUIRE_GPU=1` (as in CI, which
//! installs lavapipe) they fail instead.

mod common;

use common::{all_worlds, assert_same, conformance, conformance_of, ctf, gpu, mixed, mixed_specs};
use ctf_evo::backend::{
    cpu::CpuBackend,
    gpu::{GpuBackend, LookupMemory, SenseLayout, ShaderPath},
    Backend,
};
use ctf_evo::blocks::block_words;
use ctf_evo::config::Config;
use ctf_evo::game::{Batch, Controller, GameSpec, RUNNING};
use ctf_evo::net::Genome;
use ctf_evo::rng::Rng;
use std::sync::Arc;

/// The GPU with its lookups bound as `m` says (None, having said so, without an adapter).
fn gpu_with(m: LookupMemory) -> Option<GpuBackend> {
    gpu().map(|g| g.with_lookup_memory(m))
}

/// Play `batch` `steps` steps on the CPU and on `g` one step at a time, the whole state equal after each;
/// returns the CPU's batch.
fn same_every_step(g: &GpuBackend, batch: Batch, steps: u32, what: &str) -> Batch {
    let cpu = CpuBackend::new(Some(1)).unwrap();
    let (mut a, mut b) = (batch.clone(), batch);
    for step in 1..=steps {
        cpu.play_steps(&mut a, 1).unwrap();
        g.play_steps(&mut b, 1).unwrap();
        assert_same(&a, &b, &format!("{what}, after step {step}"));
    }
    a
}

#[test]
fn every_step_is_identical_on_a_few_games() {
    let Some(g) = gpu() else { return };
    for k in [1u32, 3, 8] {
        same_every_step(&g, mixed(k, 12, 1000, 100 + k as u64), 150, &format!("team size {k}"));
    }
}

#[test]
fn conformance_suite_on_the_gpu() {
    // 8 × 256 = 2,048 games: every world, team sizes 1 to 8, mixed controllers, to the end and in chunks
    let Some(g) = gpu() else { return };
    assert!(conformance(&g, 256, 300) >= 2000);
}

#[test]
fn the_per_sector_sensing_layout_conforms_too() {
    // CTF_GPU_SENSE=sector: sensing in a pass of its own, one invocation per (robot, sector)
    let Some(g) = gpu() else { return };
    let g = g.with_sense_layout(SenseLayout::Sector);
    assert!(g.adapter().ends_with("sensing per sector"));
    same_every_step(&g, mixed(3, 12, 1000, 77), 60, "per-sector layout");
    // the smallest and largest teams (the slots it loops over); tests/gpu_layouts.rs runs teams of 3
    // and 5 in every layout, this one included, and each team size is a compile of its own
    assert!(conformance_of(&g, &[1, 8], 48, 200) >= 96);
    // 1, 3 and 4 rays per sector: a sector walks its rays as one group of four, the last repeated
    let worlds = all_worlds();
    for rps in [1u32, 3, 4] {
        let (mut cfg, specs) = mixed_specs(3, 12, 400, 60 + rps as u64, worlds.len());
        cfg.sense.rays_per_sector = rps;
        same_every_step(
            &g,
            Batch::new(&cfg.validated().unwrap(), &worlds, &specs).unwrap(),
            30,
            &format!("per-sector layout, {rps} rays per sector"),
        );
    }
}

#[test]
fn both_lookup_layouts_conform() {
    // storage buffers (the hardware default) and uniform buffers (the software one): whichever the
    // adapter picked is also run by the whole suite above, at every team size; here the smallest and
    // largest (where the lookups are bound does not depend on the team size, and each team size is a
    // compile of its own; tests/gpu_layouts.rs runs teams of 3 and 5 in both)
    for m in [LookupMemory::Storage, LookupMemory::Uniform] {
        let Some(g) = gpu_with(m) else { return };
        assert_eq!(g.adapter().contains("lookups in uniform buffers"), m == LookupMemory::Uniform, "{}", g.adapter());
        let batch = mixed(3, 12, 1000, 78);
        assert_eq!(g.lookups_for(&batch), m);
        same_every_step(&g, batch, 60, &format!("lookups {m:?}"));
        assert!(conformance_of(&g, &[1, 8], 48, 200) >= 96);
    }
}

#[test]
fn gpu_check_lists_the_adapters_and_checks_each_in_every_layout() {
    if gpu().is_none() {
        return;
    }
    // the first adapter only, two games of each pinned set, a tiny speed run
    let args = ["gpu-check", "--adapter", "1", "--games", "2", "--speed-games", "8", "--speed-steps", "10"];
    let out = ctf(&[&args[..], &["--json"]].concat());
    let v: serde_json::Value = serde_json::from_str(&common::ok(&out)).unwrap();
    let adapter = &v["adapters"][0];
    assert_eq!(adapter["index"], 1);
    let checks = adapter["checks"].as_array().unwrap();
    // 2 sets × (4 layouts, and wgpu's compilation on Vulkan)
    let vulkan = adapter["adapter"].as_str().unwrap().contains("(Vulkan,");
    assert_eq!(checks.len(), if vulkan { 10 } else { 8 }, "{adapter}");
    for c in checks {
        assert_eq!(c["matches"], true, "{c}");
        assert_eq!(c["state_hash"], c["cpu_state_hash"], "{c}");
        assert!(c["difference"].is_null() && c["games"].as_str().unwrap().contains(", 2 games,"), "{c}");
    }
    let layouts: std::collections::HashSet<String> =
        checks.iter().map(|c| format!("{} {} {}", c["lookups"], c["sensing"], c["shader"])).collect();
    assert_eq!(layouts.len(), checks.len() / 2, "{layouts:?}");
    assert_eq!(v["matched"], v["checks"]);
    let speed = &adapter["speed"][0];
    assert!(
        speed["robot_steps_per_s"].as_f64().unwrap() > 0.0 && speed["cpu_robot_steps_per_s"].as_f64().unwrap() > 0.0
    );
    // the text says which adapter, each check, and the count
    let text = common::ok(&ctf(&[&args[..], &["--no-speed"]].concat()));
    assert!(text.contains("adapter 1: ") && text.contains("match ") && !text.contains("DIFFERS"), "{text}");
    assert!(
        text.lines().last().unwrap().contains(&format!("{} of {} checks match the CPU", checks.len(), checks.len())),
        "{text}"
    );
    // bad arguments: a clear error, a non-zero exit
    for bad in [&["gpu-check", "--adapter", "99"][..], &["gpu-check", "--games", "0"]] {
        let out = ctf(bad);
        assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("ctf: error: --"), "{bad:?}");
    }
}

#[test]
fn both_shader_paths_conform() {
    // on Vulkan: the SPIR-V the backend writes (the default there) and wgpu's own compilation of the
    // WGSL (the only path on OpenGL)
    let Some(g) = gpu() else { return };
    for path in [ShaderPath::Spirv, ShaderPath::Wgsl] {
        let g = g.clone().with_shader_path(path);
        if g.shader_path() != path {
            common::notice(&format!("{}: no {path:?} path on this adapter", g.adapter()));
            continue;
        }
        same_every_step(&g, mixed(3, 12, 1000, 79), 40, &format!("{path:?}"));
        assert!(conformance_of(&g, &[1, 8], 24, 150) >= 48);
    }
}

#[test]
fn every_sensor_setting_conforms() {
    // 1 to 4 rays per sector (30 to 120 rays: 30 and 90 end in a half group of the four-ray walk) and
    // short, default and long ranges in the uniform lookup layout; the fewest and most rays in the
    // storage one too (the rays' unrolling does not depend on where the lookups are, and each ray count
    // is a compile of its own)
    for m in [LookupMemory::Storage, LookupMemory::Uniform] {
        let Some(g) = gpu_with(m) else { return };
        let cpu = CpuBackend::new(Some(1)).unwrap();
        let worlds = all_worlds();
        let all: &[(u32, f64)] = &[(1, 12.0), (2, 5.0), (3, 12.0), (4, 30.0), (3, 2.5)];
        let settings = if m == LookupMemory::Uniform { all } else { &[(1, 12.0), (4, 30.0)] };
        for &(rps, range) in settings {
            let (mut cfg, specs) = mixed_specs(3, 24, 400, 40 + rps as u64, worlds.len());
            cfg.sense.rays_per_sector = rps;
            cfg.sense.range = range;
            let batch = Batch::new(&cfg.validated().unwrap(), &worlds, &specs).unwrap();
            let mut a = same_every_step(&g, batch.clone(), 40, &format!("{m:?}, {rps} rays per sector, range {range}"));
            cpu.play(&mut a).unwrap();
            let want = a.outcomes();
            assert_eq!(
                g.play_outcomes(batch).unwrap(),
                want,
                "{m:?}, {rps} rays per sector, range {range}: outcome records"
            );
        }
    }
}

#[test]
fn cells_beyond_the_uniform_buffer_fall_back_to_storage() {
    // pretend the uniform buffer holds 2,000 cell blocks: one world fits, all eight do not
    let Some(g) = gpu_with(LookupMemory::Uniform) else { return };
    let g = g.with_uniform_blocks(2000);
    let worlds = all_worlds();
    let (cfg, specs) = mixed_specs(2, 48, 300, 6, 1);
    let one = Batch::new(&cfg.validated().unwrap(), &worlds[6..7], &specs).unwrap();
    let all = mixed(2, 48, 300, 6);
    assert!(
        block_words(&one) <= 2000 && block_words(&all) > 2000,
        "{} and {} blocks",
        block_words(&one),
        block_words(&all)
    );
    assert_eq!(g.lookups_for(&one), LookupMemory::Uniform);
    assert_eq!(g.lookups_for(&all), LookupMemory::Storage);
    let cpu = CpuBackend::new(Some(1)).unwrap();
    for (name, batch) in [("one world", one), ("all worlds", all)] {
        let (mut a, mut b) = (batch.clone(), batch.clone());
        cpu.play(&mut a).unwrap();
        g.play(&mut b).unwrap();
        assert_same(&a, &b, name);
        assert_eq!(g.play_outcomes(batch).unwrap(), a.outcomes(), "{name}: outcome records");
    }
}

#[test]
fn a_lost_device_is_a_clear_error_and_the_batch_is_untouched() {
    if gpu().is_none() {
        return;
    }
    // a device of its own: the shared one must live on
    let g = GpuBackend::new(true).unwrap();
    let mut b = mixed(3, 8, 200, 5);
    let before = b.clone();
    g.play_steps(&mut b, 10).unwrap();
    let after_ten = b.clone();
    g.lose_device();
    let e = g.play(&mut b).expect_err("played on a destroyed device");
    let msg = format!("{e:#}");
    assert!(msg.contains("was lost") && msg.contains("no result was kept"), "{msg}");
    assert_same(&after_ten, &b, "a failed call changed the batch");
    assert!(format!("{:#}", g.play_outcomes(before).unwrap_err()).contains("was lost"));
}

#[test]
fn a_validation_error_is_a_clear_error_and_the_batch_is_untouched() {
    let Some(g) = gpu() else { return };
    let bad = g.clone().with_invalid_dispatch();
    let mut b = mixed(3, 8, 200, 5);
    let before = b.clone();
    let msg = format!("{:#}", bad.play(&mut b).expect_err("a refused dispatch went unnoticed"));
    assert!(msg.contains("GPU error on") && msg.contains("no result was kept"), "{msg}");
    assert_same(&before, &b, "a failed call changed the batch");
    let msg = format!("{:#}", bad.play_outcomes(before.clone()).expect_err("a refused dispatch went unnoticed"));
    assert!(msg.contains("GPU error on"), "{msg}");
    // the device is still usable: the same batch then plays as on the CPU
    g.play(&mut b).unwrap();
    let mut c = before;
    CpuBackend::new(Some(1)).unwrap().play(&mut c).unwrap();
    assert_same(&c, &b, "after a validation error");
}

#[test]
fn chunks_of_steps_equal_one_run() {
    let Some(g) = gpu() else { return };
    let mut a = mixed(3, 64, 500, 9);
    let mut b = a.clone();
    g.play(&mut a).unwrap();
    while b.games.iter().any(|x| x.outcome == RUNNING) {
        g.play_steps(&mut b, 37).unwrap();
    }
    assert_same(&a, &b, "chunked");
}

#[test]
fn no_adapter_is_a_clear_error() {
    // WGPU_BACKEND set but empty enables no graphics backend, so no adapter can be found
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ctf"))
        .args(["play", "--games", "1", "--backend", "gpu"])
        .env("WGPU_BACKEND", "")
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("backend gpu: no GPU adapter found"), "{err}");
    // auto falls back to the CPU and says so
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ctf"))
        .args(["play", "--games", "1", "--backend", "auto"])
        .env("WGPU_BACKEND", "")
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("using the CPU") && err.contains("backend: cpu"), "{err}");
}

#[test]
fn vulkan_is_chosen_before_opengl_and_opengl_when_asked_for() {
    // at the same rank (both software here), Vulkan before OpenGL, unless WGPU_BACKEND narrows the search
    if std::env::var_os("WGPU_BACKEND").is_none() {
        if let Some(g) = gpu() {
            assert!(!g.adapter().contains("(Gl,"), "{}", g.adapter());
        }
    }
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_ctf"))
        .args(["play", "--games", "1", "--backend", "gpu"])
        .env("WGPU_BACKEND", "gl")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    // asked for, it is used where the machine has an OpenGL adapter, and none is found where it has
    // none: which one, this process asks wgpu itself (CI, CTF_REQUIRE_GPU=1, installs llvmpipe's)
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let has_gl = !pollster::block_on(instance.enumerate_adapters(wgpu::Backends::GL)).is_empty();
    if std::env::var("CTF_REQUIRE_GPU").as_deref() == Ok("1") {
        assert!(has_gl, "CTF_REQUIRE_GPU=1 but wgpu offers no OpenGL adapter");
    }
    if has_gl {
        assert!(out.status.success() && err.contains("(Gl,"), "{err}");
    } else {
        assert!(!out.status.success() && err.contains("no GPU adapter found"), "{err}");
    }
}

#[test]
fn batches_larger_than_a_binding_are_split_with_the_same_results() {
    let Some(g) = gpu() else { return };
    // 60 KiB per binding forces many parts (the eight worlds' cell blocks alone take 59.4 KiB, in the
    // storage layout of hardware GPUs)
    let small = g.with_max_binding(60 * 1024);
    let cpu = CpuBackend::new(None).unwrap();
    for k in [1u32, 8] {
        let worlds = all_worlds();
        let mut cfg = Config::default();
        cfg.game.team_size = k;
        cfg.game.max_steps = 200;
        let mut rng = Rng::new(k as u64, 21);
        let specs: Vec<GameSpec> = (0..120)
            .map(|i| {
                let c = |rng: &mut Rng| match rng.below(4) {
                    0 => Controller::Kb,
                    1 => Controller::Idle,
                    2 => Controller::Oracle,
                    _ => {
                        let (h, n) = (rng.below(20) as usize, 10 + rng.below(1500) as usize);
                        Controller::Net(Arc::new(Genome::random(rng, h, n)))
                    }
                };
                let (red, green) = (c(&mut rng), c(&mut rng));
                GameSpec { world: i % worlds.len(), start_seed: rng.next_u64(), red, green }
            })
            .collect();
        let mut a = Batch::new(&cfg.validated().unwrap(), &worlds, &specs).unwrap();
        let mut b = a.clone();
        let parts = small.split(&b).unwrap().len();
        assert!(parts > 3, "only {parts} parts: the test does not split");
        let outcomes = small.play_outcomes(b.clone()).unwrap();
        cpu.play(&mut a).unwrap();
        small.play(&mut b).unwrap();
        assert_same(&a, &b, &format!("split batch ({parts} parts), team size {k}"));
        assert_eq!(outcomes, a.outcomes(), "outcome records of a split batch ({parts} parts), team size {k}");
    }
}

#[test]
fn mirrored_hidden_recurrent_and_role_networks_conform() {
    // the coevolution network kinds (src/evolve/mirror.rs): hidden pairs fed by sector filters, with and
    // without self-connections, and with the role input, built as a run builds them, against kb and each
    // other, every step equal; teams of 3 and 4 (role values in thirds, truncated)
    use ctf_evo::config::{NetConfig, NetworkKind};
    use ctf_evo::evolve::{mirror, mutate};
    let Some(g) = gpu() else { return };
    let caps = NetConfig::default();
    let net = |kind: NetworkKind, seed: u64, role: bool| {
        let mut rng = Rng::new(seed, 3);
        let mut n = Genome { hidden: 0, connections: Vec::new() };
        for _ in 0..12 {
            mutate::perturb_sectors(&mut n, &mut rng, 0.5, &caps);
            mirror::perturb_hidden(&mut n, &mut rng, 0.8, kind, &caps);
            if role {
                mirror::perturb_role(&mut n, &mut rng, 0.8, &caps);
            }
        }
        assert!(n.hidden >= 2 && mirror::is_mirrored(&n) && n.uses_role() == role);
        Controller::Net(Arc::new(n))
    };
    let (hidden, recurrent) = (net(NetworkKind::Hidden, 1, false), net(NetworkKind::Recurrent, 2, false));
    let (role_hidden, role_recurrent) = (net(NetworkKind::Hidden, 3, true), net(NetworkKind::Recurrent, 4, true));
    let worlds = all_worlds();
    let pairs = [
        (hidden.clone(), Controller::Kb),
        (Controller::Kb, recurrent.clone()),
        (recurrent, hidden),
        (role_hidden.clone(), Controller::Kb),
        (role_recurrent.clone(), role_hidden),
        (Controller::Idle, role_recurrent),
    ];
    for k in [3, 4] {
        let mut cfg = Config::default();
        cfg.game.max_steps = 300;
        cfg.game.team_size = k;
        let specs: Vec<GameSpec> = (0..24)
            .map(|i| {
                let (red, green) = pairs[i % pairs.len()].clone();
                GameSpec { world: i % worlds.len(), start_seed: 900 + i as u64, red, green }
            })
            .collect();
        let batch = Batch::new(&cfg.validated().unwrap(), &worlds, &specs).unwrap();
        let end = same_every_step(&g, batch, 300, &format!("mirrored networks, teams of {k}"));
        assert!(end.games.iter().any(|x| x.outcome != RUNNING), "some game ends");
    }
}

#[test]
fn the_oracle_conforms() {
    // the map-aware oracle (src/oracle.rs, shaders/oracle.wgsl) against every other kind of side and
    // itself, in every world, teams of 1, 3 and 8: every step equal
    let Some(g) = gpu() else { return };
    let worlds = all_worlds();
    let net = Controller::Net(Arc::new(Genome::random_default(5)));
    let pairs = [
        (Controller::Oracle, Controller::Kb),
        (Controller::Idle, Controller::Oracle),
        (Controller::Oracle, Controller::Oracle),
        (net, Controller::Oracle),
    ];
    for k in [1u32, 3, 8] {
        let mut cfg = Config::default();
        cfg.game.team_size = k;
        cfg.game.max_steps = 300;
        let specs: Vec<GameSpec> = (0..24)
            .map(|i| {
                let (red, green) = pairs[i % 4].clone();
                GameSpec { world: i % worlds.len(), start_seed: 40 + i as u64, red, green }
            })
            .collect();
        let batch = Batch::new(&cfg.validated().unwrap(), &worlds, &specs).unwrap();
        let end = same_every_step(&g, batch, 300, &format!("the oracle, teams of {k}"));
        assert!(end.games.iter().any(|x| x.outcome != RUNNING), "some game ends");
    }
}
