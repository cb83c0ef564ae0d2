//! Robot-steps per second of the GPU backend on the default game, against batch size (the same workload
//! as `cpu_step`). Skips, saying so, when no GPU adapter exists. On a machine without a GPU, lavapipe
//! (`apt-get install mesa-vulkan-drivers`) runs it on the CPU.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use ctf_evo::backend::{gpu::GpuBackend, Backend};
use ctf_evo::config::Config;

fn gpu_step(c: &mut Criterion) {
    let backend = match GpuBackend::new(true) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("gpu_step: skipped, no GPU adapter ({e:#})");
            return;
        }
    };
    eprintln!("gpu_step on {}", backend.adapter());
    let cfg = Config::default();
    let mut group = c.benchmark_group("gpu_robot_steps");
    group.sample_size(10);
    for games in [1usize, 10, 100, 1000] {
        let batch = ctf_evo::bench::workload(&cfg, games, 50, 1).unwrap();
        let mut probe = batch.clone();
        backend.play(&mut probe).unwrap();
        group.throughput(Throughput::Elements(probe.robot_steps()));
        group.bench_function(format!("{games}_games"), |b| b.iter_batched(|| batch.clone(), |mut bt| backend.play(&mut bt).unwrap(), BatchSize::LargeInput));
    }
    group.finish();
}

criterion_group!(benches, gpu_step);
criterion_main!(benches);
