//! Timing of the GPU step loop, for `exploder bench`.

use exploder_sim::Simulation;

use crate::context::{AdapterSummary, GpuContext};
use crate::error::GpuError;
use crate::platform::Instant;
use crate::simulation::{GpuOptions, GpuSimulation};

/// How fast the GPU stepped a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchResult {
    /// Wall-clock seconds for all steps, waiting for completion included, upload excluded.
    pub seconds: f64,
    /// Steps taken.
    pub steps: u64,
    /// Fragments stepped (padding excluded).
    pub fragments: usize,
    /// `fragments · steps / seconds`.
    pub fragment_steps_per_second: f64,
    /// The adapter that ran them.
    pub adapter: AdapterSummary,
}

/// Uploads `sim`, then times `steps` steps from its current state until the GPU is done.
/// One untimed step first takes pipeline warm-up (driver JIT, first-use allocation)
/// out of the figure; the timed steps start one step later than `sim`.
pub fn bench_gpu(ctx: &GpuContext, sim: &Simulation, steps: u64) -> Result<BenchResult, GpuError> {
    bench_gpu_with(ctx, sim, steps, GpuOptions::default())
}

/// [`bench_gpu`] with explicit [`GpuOptions`] (for example `max_fused_steps: 0`, to
/// time the one-step kernel alone).
pub fn bench_gpu_with(
    ctx: &GpuContext,
    sim: &Simulation,
    steps: u64,
    opts: GpuOptions,
) -> Result<BenchResult, GpuError> {
    let mut gpu = GpuSimulation::with_options(ctx, sim, opts)?;
    gpu.run_steps(1)?;
    gpu.wait_idle()?;
    let start = Instant::now();
    gpu.run_steps(steps)?;
    gpu.wait_idle()?;
    let seconds = start.elapsed().as_secs_f64();
    let fragments = gpu.fragment_count();
    Ok(BenchResult {
        seconds,
        steps,
        fragments,
        fragment_steps_per_second: if seconds > 0.0 {
            fragments as f64 * steps as f64 / seconds
        } else {
            0.0
        },
        adapter: ctx.summary.clone(),
    })
}
