//! Robot-steps per second of each backend on the default game (3 v 3, 60 rays, random networks of about
//! 50 connections; `ctf_evo::bench::workload`), against batch size. `cargo bench` prints the time per
//! batch and, as throughput, robot-steps per second ("elem/s"). The GPU group is skipped, saying so,
//! when no adapter exists; on a machine without a GPU, lavapipe (`apt-get install mesa-vulkan-drivers`)
//! runs it on the CPU. `cargo bench -- cpu` or `-- gpu` runs one group.
//!
//! `CTF_BENCH_GAMES` (default `1,10,100,1000`) lists the batch sizes and `CTF_BENCH_MAX_STEPS` (default
//! the game's 1000) caps each game, so that a GPU's whole curve fits in minutes, e.g.
//! `CTF_BENCH_GAMES=1,64,4096,65536 CTF_BENCH_MAX_STEPS=200 cargo bench --bench robot_steps -- gpu`.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use ctf_evo::backend::{cpu::CpuBackend, gpu::GpuBackend, Backend};
use ctf_evo::config::Config;

/// Environment variable `name` as a comma-separated list of positive numbers, or `default` when it is
/// unset; anything else stops the bench with a message naming the variable.
fn env_list<T: std::str::FromStr + Clone + Default + PartialOrd>(name: &str, default: &[T]) -> Vec<T> {
    let Ok(v) = std::env::var(name) else { return default.to_vec() };
    let list: Option<Vec<T>> = v.split(',').map(|x| x.trim().parse::<T>().ok().filter(|n| *n > T::default())).collect();
    match list {
        Some(l) if !l.is_empty() => l,
        _ => {
            eprintln!("{name}={v:?}: expected positive whole numbers separated by commas");
            std::process::exit(2);
        }
    }
}

fn batch_sizes(c: &mut Criterion, group: &str, backend: &dyn Backend) {
    let mut cfg = Config::default();
    match env_list::<u32>("CTF_BENCH_MAX_STEPS", &[cfg.game.max_steps])[..] {
        [steps] => cfg.game.max_steps = steps,
        _ => {
            eprintln!("CTF_BENCH_MAX_STEPS takes one number");
            std::process::exit(2);
        }
    }
    let cfg = match cfg.validated() {
        Ok(cfg) => cfg,
        Err(e) => {
            eprintln!("CTF_BENCH_MAX_STEPS: {e:#}");
            std::process::exit(2);
        }
    };
    let mut g = c.benchmark_group(group);
    g.sample_size(10);
    for games in env_list::<usize>("CTF_BENCH_GAMES", &[1, 10, 100, 1000]) {
        let batch = ctf_evo::bench::workload(&cfg, games, 50, 1).unwrap();
        let mut probe = batch.clone();
        backend.play(&mut probe).unwrap();
        g.throughput(Throughput::Elements(probe.robot_steps()));
        g.bench_function(format!("{games}_games"), |b| {
            b.iter_batched(|| batch.clone(), |bt| backend.play_outcomes(bt).unwrap(), BatchSize::LargeInput)
        });
    }
    g.finish();
}

fn robot_steps(c: &mut Criterion) {
    batch_sizes(c, "cpu_robot_steps", &CpuBackend::new(None).unwrap());
    match GpuBackend::new(true) {
        Ok(gpu) => {
            eprintln!("gpu_robot_steps on {}", gpu.adapter());
            batch_sizes(c, "gpu_robot_steps", &gpu);
        }
        Err(e) => eprintln!("gpu_robot_steps: skipped, no GPU adapter ({e:#})"),
    }
}

criterion_group!(benches, robot_steps);
criterion_main!(benches);
