//! GPU steps at 10k, 100k and 1M fragments with 2 active bombs, waiting for completion
//! (the same scenes as exploder-sim's `rk4_step` bench), with the default engine
//! (`rk4_window`, many steps per dispatch) and with the one-step kernel `rk4_step`
//! alone; and `rk4_window` at 100k fragments with 1 to 64 bombs (`gpu_steps_by_bombs`,
//! parameter = bombs), across the unrolled windows (up to 8 bombs) and the dynamic
//! ones. Criterion reports elements (= fragment-steps) per second. Without an adapter
//! the bench says so and does nothing.
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use exploder_gpu::{BackendChoice, GpuContext, GpuOptions, GpuSimulation};
use exploder_sim::synthetic::bench_simulation;

/// Steps per measured iteration (as `exploder bench`): one submission, one wait.
const STEPS: u64 = 20;

fn gpu_step(c: &mut Criterion) {
    let ctx = match GpuContext::new(BackendChoice::Auto) {
        Ok(ctx) => ctx,
        Err(e) => {
            eprintln!("gpu_step: skipped, {e}");
            return;
        }
    };
    eprintln!("gpu_step on {}", ctx.summary);
    let one_step = GpuOptions {
        max_fused_steps: 0,
        ..GpuOptions::default()
    };
    let by_fragments = [10_000usize, 100_000, 1_000_000].map(|n| (n, 2, n));
    for (name, opts) in [
        ("gpu_steps_2_bombs", GpuOptions::default()),
        ("gpu_one_step_2_bombs", one_step),
    ] {
        bench_group(c, &ctx, name, opts, &by_fragments);
    }
    let by_bombs = [1usize, 2, 4, 7, 8, 9, 16, 64].map(|b| (100_000, b, b));
    bench_group(
        c,
        &ctx,
        "gpu_steps_by_bombs",
        GpuOptions::default(),
        &by_bombs,
    );
}

/// Benchmarks `(fragments, bombs, parameter)` cases.
fn bench_group(
    c: &mut Criterion,
    ctx: &GpuContext,
    name: &str,
    opts: GpuOptions,
    cases: &[(usize, usize, usize)],
) {
    let mut group = c.benchmark_group(name);
    group.sample_size(10);
    for &(n, bombs, param) in cases {
        let sim = bench_simulation(n, bombs);
        let Ok(mut g) = GpuSimulation::with_options(ctx, &sim, opts) else {
            eprintln!("gpu_step: could not upload {n} fragments");
            continue;
        };
        group.throughput(Throughput::Elements(n as u64 * STEPS));
        group.bench_with_input(BenchmarkId::from_parameter(param), &param, |b, _| {
            b.iter(|| {
                // The bombs last 100 s (24 000 steps): start over well before they end,
                // so every measured step does the full work.
                if g.steps() > 20_000 {
                    let ok = g.upload(&sim);
                    assert!(ok.is_ok(), "{ok:?}");
                }
                let ok = g.run_steps(STEPS).and_then(|()| g.wait_idle());
                assert!(ok.is_ok(), "{ok:?}");
            });
        });
    }
    group.finish();
}

criterion_group!(benches, gpu_step);
criterion_main!(benches);
