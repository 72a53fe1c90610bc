//! A timeline keyframe on the GPU engine, the old way beside the new, at 100k and 1M
//! fragments: taken by reading the state back (`read_state`) or copied on the device
//! (`snapshot`), and put back by uploading it (`upload`) or copying it back
//! (`restore_snapshot`), each waited for. Criterion reports elements (= fragments) per
//! second. Without an adapter the bench says so and does nothing.
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use exploder_gpu::{BackendChoice, GpuContext, GpuSimulation};
use exploder_sim::synthetic::bench_simulation;

fn keyframes(c: &mut Criterion) {
    let ctx = match GpuContext::new(BackendChoice::Auto) {
        Ok(ctx) => ctx,
        Err(e) => {
            eprintln!("gpu_keyframes: skipped, {e}");
            return;
        }
    };
    eprintln!("gpu_keyframes on {}", ctx.summary);
    let mut group = c.benchmark_group("gpu_keyframe");
    group.sample_size(10);
    for n in [100_000usize, 1_000_000] {
        let mut sim = bench_simulation(n, 2);
        let Ok(mut g) = GpuSimulation::new(&ctx, &sim) else {
            eprintln!("gpu_keyframes: could not upload {n} fragments");
            continue;
        };
        let ok = g.run_steps(20).and_then(|()| g.wait_idle());
        assert!(ok.is_ok(), "{ok:?}");
        let given = sim.given_bombs().to_vec();
        let snap = g.snapshot().unwrap_or_else(|e| panic!("{e}"));
        group.throughput(Throughput::Elements(n as u64));
        group.bench_function(BenchmarkId::new("take_by_readback", n), |b| {
            b.iter(|| g.read_state(&mut sim).unwrap_or_else(|e| panic!("{e}")));
        });
        group.bench_function(BenchmarkId::new("take_on_device", n), |b| {
            b.iter(|| {
                let s = g.snapshot().unwrap_or_else(|e| panic!("{e}"));
                g.wait_idle().unwrap_or_else(|e| panic!("{e}"));
                s
            });
        });
        group.bench_function(BenchmarkId::new("restore_by_upload", n), |b| {
            b.iter(|| {
                g.upload(&sim).unwrap_or_else(|e| panic!("{e}"));
                g.wait_idle().unwrap_or_else(|e| panic!("{e}"));
            });
        });
        group.bench_function(BenchmarkId::new("restore_on_device", n), |b| {
            b.iter(|| {
                g.restore_snapshot(&snap, &given)
                    .unwrap_or_else(|e| panic!("{e}"));
                g.wait_idle().unwrap_or_else(|e| panic!("{e}"));
            });
        });
    }
    group.finish();
}

criterion_group!(benches, keyframes);
criterion_main!(benches);
