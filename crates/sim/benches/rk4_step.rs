//! One RK4 step of the CPU reference at 10k, 100k and 1M fragments with 2 active
//! bombs, in paper mode and with the rigid physics of `exploder bench --physics rigid`
//! (rotation, mass ∝ area, gravity, drag, ground). Criterion reports elements
//! (= fragment-steps) per second.
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use exploder_sim::Simulation;
use exploder_sim::synthetic::{bench_rigid_physics, bench_simulation};

fn rk4_step(c: &mut Criterion) {
    step_group(c, "rk4_step_2_bombs", |n| bench_simulation(n, 2));
}

fn rigid_step(c: &mut Criterion) {
    step_group(c, "rigid_step_2_bombs", |n| {
        bench_simulation(n, 2).with_physics(bench_rigid_physics())
    });
}

fn step_group(c: &mut Criterion, name: &str, scene: impl Fn(usize) -> Simulation) {
    let mut group = c.benchmark_group(name);
    group.sample_size(20);
    for n in [10_000usize, 100_000, 1_000_000] {
        let start = scene(n);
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

criterion_group!(benches, rk4_step, rigid_step);
criterion_main!(benches);
