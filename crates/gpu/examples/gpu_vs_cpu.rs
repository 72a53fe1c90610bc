//! Times the CPU reference and the GPU engine on the same scene.
//!
//! `cargo run --release -p exploder-gpu --example gpu_vs_cpu -- [fragments] [steps] [bombs]`
//! (defaults: 1 000 000 fragments, 20 steps, 2 bombs) on
//! `exploder_sim::synthetic::bench_simulation`, where every bomb is active and reaches
//! every fragment, so every fragment-step does the full work on both engines.

use std::time::Instant;

use exploder_gpu::chunk::{max_blocks_per_chunk, plan_chunks};
use exploder_gpu::{BackendChoice, GpuContext, GpuOptions, bench_gpu, bench_gpu_with};
use exploder_sim::synthetic::bench_simulation;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let fragments: usize = args
        .next()
        .map(|a| a.parse())
        .transpose()?
        .unwrap_or(1_000_000);
    let steps: u64 = args.next().map(|a| a.parse()).transpose()?.unwrap_or(20);
    let bombs: usize = args.next().map(|a| a.parse()).transpose()?.unwrap_or(2);
    let mut sim = bench_simulation(fragments, bombs);
    println!("{fragments} fragments, {bombs} bombs, {steps} steps");
    let ctx = GpuContext::new(BackendChoice::Auto)?;
    let l = ctx.limits();
    let binding = l.max_storage_buffer_binding_size.min(l.max_buffer_size);
    let chunks = plan_chunks(
        sim.fragments.rest.len() as u64,
        max_blocks_per_chunk(binding),
    )
    .len();
    println!(
        "GPU: {} — storage binding {} MiB: {chunks} chunk(s)",
        ctx.summary,
        binding >> 20
    );

    let r = bench_gpu(&ctx, &sim, steps)?;
    println!(
        "GPU, fused steps (rk4_window): {:.3} s = {:.3e} fragment-steps/s",
        r.seconds, r.fragment_steps_per_second
    );
    let one = GpuOptions {
        max_fused_steps: 0,
        ..GpuOptions::default()
    };
    let r = bench_gpu_with(&ctx, &sim, steps, one)?;
    println!(
        "GPU, one step per dispatch (rk4_step): {:.3} s = {:.3e} fragment-steps/s",
        r.seconds, r.fragment_steps_per_second
    );
    sim.step(); // the same warm-up as bench_gpu
    let t = Instant::now();
    sim.run_steps(steps);
    let s = t.elapsed().as_secs_f64();
    println!(
        "CPU ({} hardware threads): {s:.3} s = {:.3e} fragment-steps/s",
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        fragments as f64 * steps as f64 / s
    );
    Ok(())
}
