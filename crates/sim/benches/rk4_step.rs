//! One RK4 step of the CPU reference at 10k, 100k and 1M fragments with 2 active
//! bombs. Criterion reports elements (= fragment-steps) per second.
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use exploder_sim::synthetic::bench_simulation;

fn rk4_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("rk4_step_2_bombs");
    group.sample_size(20);
    for n in [10_000usize, 100_000, 1_000_000] {
        let start = bench_simulation(n, 2);
        let mut sim = start.clone();
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                // The bombs last 100 s (24 000 steps): start over well before they end,
                // so every measured step does the full work.
                if sim.steps() > 20_000 {
                    sim.clone_from(&start);
                }
                sim.step()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, rk4_step);
criterion_main!(benches);
