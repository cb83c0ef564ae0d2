//! Robot-steps per second of each backend on the default game (3 v 3, 60 rays, random networks of about
//! 50 connections; `ctf_evo::bench::workload`), against batch size. `cargo bench` prints the time per
//! batch and, as throughput, robot-steps per second ("elem/s"). The GPU group is skipped, saying so,
//! when no adapter exists; on a machine without a GPU, lavapipe (`apt-get install mesa-vulkan-drivers`)
//! runs it on the CPU. `cargo bench -- cpu` or `-- gpu` runs one group.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use ctf_evo::backend::{cpu::CpuBackend, gpu::GpuBackend, Backend};
use ctf_evo::config::Config;

fn batch_sizes(c: &mut Criterion, group: &str, backend: &dyn Backend) {
    let cfg = Config::default();
    let mut g = c.benchmark_group(group);
    g.sample_size(10);
    for games in [1usize, 10, 100, 1000] {
        let batch = ctf_evo::bench::workload(&cfg, games, 50, 1).unwrap();
        let mut probe = batch.clone();
        backend.play(&mut probe).unwrap();
        g.throughput(Throughput::Elements(probe.robot_steps()));
        g.bench_function(format!("{games}_games"), |b| b.iter_batched(|| batch.clone(), |bt| backend.play_outcomes(bt).unwrap(), BatchSize::LargeInput));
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
