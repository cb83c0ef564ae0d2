//! Robot-steps per second of the CPU backend on the default game (3 v 3, 60 rays, random networks of
//! about 50 connections), against batch size. `cargo bench` prints time per batch and, as throughput,
//! robot-steps per second ("elem/s").

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use ctf_evo::backend::{cpu::CpuBackend, Backend};
use ctf_evo::config::Config;

fn cpu_step(c: &mut Criterion) {
    let cfg = Config::default();
    let backend = CpuBackend::new(None).unwrap();
    let mut group = c.benchmark_group("cpu_robot_steps");
    group.sample_size(10);
    for games in [1usize, 10, 100, 1000] {
        let batch = ctf_evo::bench::workload(&cfg, games, 50, 1).unwrap();
        let mut probe = batch.clone();
        backend.play(&mut probe).unwrap();
        group.throughput(Throughput::Elements(probe.robot_steps()));
        group.bench_function(format!("{games}_games"), |b| {
            b.iter_batched(|| batch.clone(), |mut bt| backend.play(&mut bt).unwrap(), BatchSize::LargeInput)
        });
    }
    group.finish();
}

criterion_group!(benches, cpu_step);
criterion_main!(benches);
