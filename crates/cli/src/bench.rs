//! `exploder bench`: CPU and GPU fragment-steps per second on a synthetic scene (or on
//! a scene file, [`crate::bench_scene`]), in the same process.

use std::sync::Arc;
use std::time::Instant;

use exploder_sim::Simulation;
use exploder_sim::synthetic::{bench_rigid_physics, bench_simulation};

use exploder_engine::{Engine, EngineKind, open_context};
use exploder_gpu::{AdapterSummary, GpuContext};

use crate::engine_args::BackendArgs;
use crate::usage::UsageError;

/// Arguments of `exploder bench`.
#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Time whole runs of this scene file (from time 0, `--steps` steps, default its
    /// duration; `--repeat` default 1) instead of the synthetic scene, and count the
    /// bomb terms a fragment-step sums.
    #[arg(long, value_name = "FILE")]
    pub scene: Option<std::path::PathBuf>,
    /// Sum every active bomb for every fragment, as before culling (the same bits;
    /// for comparing).
    #[arg(long)]
    pub no_cull: bool,
    /// Number of fragments.
    #[arg(long, default_value_t = 1_000_000)]
    pub fragments: usize,
    /// Number of bombs, all active for the whole run.
    #[arg(long, default_value_t = 2)]
    pub bombs: usize,
    /// RK4 steps to time on each engine (default 20).
    #[arg(long)]
    pub steps: Option<u64>,
    /// Timed runs of `--steps` steps per engine, CPU and GPU taking turns; the figures
    /// are the medians (a shared machine's noise hits both engines alike; default 5).
    #[arg(long)]
    pub repeat: Option<usize>,
    /// `--backend`.
    #[command(flatten)]
    pub backend: BackendArgs,
    /// The physics of the synthetic scene: `paper` (docs/model.md §2–4) or `rigid` (docs/model.md §5:
    /// rotation from torque, mass ∝ area, gravity −9.81 in y, drag and angular drag
    /// 0.1 /s, a ground at y = −1 with restitution 0.3 and friction 0.5).
    #[arg(long, value_enum, default_value_t = BenchPhysics::Paper)]
    pub physics: BenchPhysics,
    /// Skip the CPU engine (for very large GPU runs).
    #[arg(long, conflicts_with = "cpu_only")]
    pub gpu_only: bool,
    /// Skip the GPU engine.
    #[arg(long)]
    pub cpu_only: bool,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// How meshes are read (`--allow-outside-paths`, with `--scene`).
    #[command(flatten)]
    pub load: crate::load_args::LoadArgs,
}

/// The physics `exploder bench` times.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum BenchPhysics {
    /// The paper's model (every docs/model.md §5 extension off).
    Paper,
    /// Rigid fragments: [`bench_rigid_physics`].
    Rigid,
}

impl BenchPhysics {
    fn name(self) -> &'static str {
        match self {
            BenchPhysics::Paper => "paper",
            BenchPhysics::Rigid => "rigid",
        }
    }
}

/// Runs the benchmark and prints the figures.
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    if args.fragments == 0 || args.steps == Some(0) || args.repeat == Some(0) {
        return Err(UsageError("--fragments, --steps and --repeat must be ≥ 1".into()).into());
    }
    if let Some(scene) = &args.scene {
        return crate::bench_scene::run(args, scene);
    }
    let (steps, repeat) = (args.steps.unwrap_or(20), args.repeat.unwrap_or(5));
    let mut sim = bench_simulation(args.fragments, args.bombs);
    sim.set_cull(!args.no_cull);
    if args.physics == BenchPhysics::Rigid {
        sim.set_physics(bench_rigid_physics());
    }
    // Each engine takes a warm-up step, then `repeat` runs; past the bombs' end the
    // steps would do less work and the figures would be wrong.
    let total = (steps as u128) * (repeat as u128) + 1;
    let active = active_steps(&sim);
    if total > u128::from(active) {
        return Err(UsageError(format!(
            "--steps × --repeat: at most {} steps in all (the synthetic bombs stay active \
             for {active} steps), got {} × {}",
            active.saturating_sub(1),
            steps,
            repeat
        ))
        .into());
    }
    let (cpu, gpu) = warm_engines(args, &sim)?;
    let adapter = gpu.as_ref().and_then(|g| g.adapter().cloned());
    let work = args.fragments as f64 * steps as f64;
    let (cpu_runs, gpu_runs) = timed_rates(cpu, gpu, steps, repeat, work)?;
    let cpu_rate = median(&cpu_runs);
    let gpu_rate = median(&gpu_runs);
    let ratio = match (cpu_rate, gpu_rate) {
        (Some(c), Some(g)) => Some(g / c),
        _ => None,
    };
    if args.json {
        let obj = serde_json::json!({
            "fragments": args.fragments,
            "bombs": args.bombs,
            "physics": args.physics.name(),
            "steps": steps,
            "cpu_fragment_steps_per_second": cpu_rate,
            "gpu_fragment_steps_per_second": gpu_rate,
            "ratio": ratio,
            "adapter": adapter.as_ref().map(|a| a.name.clone()),
            "backend": adapter.as_ref().map(|a| a.backend.clone()),
            "cpu_threads": rayon::current_num_threads(),
            "repeat": repeat,
            "cpu_runs": cpu_runs,
            "gpu_runs": gpu_runs,
        });
        outln!("{obj}");
        return Ok(());
    }
    let m = |r: Option<f64>| r.map_or("-".to_string(), |r| format!("{:.1} M", r / 1e6));
    outln!("fragments   {}", args.fragments);
    outln!("bombs       {} (active throughout)", args.bombs);
    outln!("physics     {}", args.physics.name());
    outln!("steps       {} per run, median of {} runs", steps, repeat);
    outln!(
        "cpu         {} fragment-steps/s ({} threads)",
        m(cpu_rate),
        rayon::current_num_threads()
    );
    outln!("gpu         {} fragment-steps/s", m(gpu_rate));
    if let Some(r) = ratio {
        outln!("gpu / cpu   {r:.2}×");
    }
    print_adapter(adapter.as_ref());
    Ok(())
}

/// The engines to time, each after one untimed step: the CPU one unless `--gpu-only`,
/// the GPU one on any adapter (software ones too) unless `--cpu-only` or none opens.
fn warm_engines(
    args: &BenchArgs,
    sim: &Simulation,
) -> anyhow::Result<(Option<Engine>, Option<Engine>)> {
    let cpu = (!args.gpu_only).then(|| {
        let mut cpu = Engine::cpu_engine(sim.clone());
        // Warm the caches and the thread pool (the CPU engine cannot fail).
        let _ = cpu.run_steps(1);
        cpu
    });
    let gpu = match gpu_context(args)? {
        Some(ctx) => {
            let mut gpu = Engine::with_context(Some(ctx), sim)?;
            // The first step compiles pipelines and finishes the upload: not timed.
            gpu.run_steps(1)?;
            gpu.finish()?;
            Some(gpu)
        }
        None => None,
    };
    Ok((cpu, gpu))
}

/// `repeat` runs of `steps` steps on each engine, taking turns: each run's
/// fragment-steps per second (`work` fragment-steps per run). Every bomb of the
/// synthetic scene stays active, so each run does the same work.
fn timed_rates(
    mut cpu: Option<Engine>,
    mut gpu: Option<Engine>,
    steps: u64,
    repeat: usize,
    work: f64,
) -> anyhow::Result<(Vec<f64>, Vec<f64>)> {
    let (mut cpu_runs, mut gpu_runs) = (Vec::new(), Vec::new());
    for _ in 0..repeat {
        if let Some(cpu) = &mut cpu {
            let t = Instant::now();
            cpu.run_steps(steps)?;
            cpu_runs.push(work / t.elapsed().as_secs_f64());
        }
        if let Some(gpu) = &mut gpu {
            let t = Instant::now();
            gpu.run_steps(steps)?;
            gpu.finish()?;
            gpu_runs.push(work / t.elapsed().as_secs_f64());
        }
    }
    Ok((cpu_runs, gpu_runs))
}

/// The GPU context to time the GPU engine on (any adapter, software ones too): none
/// with `--cpu-only`, or, with a note, when none opens.
pub(crate) fn gpu_context(args: &BenchArgs) -> Result<Option<Arc<GpuContext>>, UsageError> {
    let kind = match args.cpu_only {
        true => EngineKind::Cpu,
        false => EngineKind::Gpu,
    };
    let choice = args.backend.choice()?;
    Ok(open_context(kind, choice).unwrap_or_else(|e| {
        eprintln!("note: timing the CPU engine only: {e}");
        None
    }))
}

/// The `adapter` line of both benches' text report.
pub fn print_adapter(adapter: Option<&AdapterSummary>) {
    match adapter {
        Some(a) => outln!("adapter     {} ({}, {})", a.name, a.backend, a.device_type),
        None => outln!("adapter     none"),
    }
}

/// How many whole steps every bomb of `sim` is active for, at all stage times (all of
/// them start at 0 in the synthetic scene).
fn active_steps(sim: &Simulation) -> u64 {
    let end = sim
        .bombs()
        .iter()
        .map(|b| b.start + b.duration)
        .fold(f32::INFINITY, f32::min);
    // A step's last stage is at (s + 1)·h, which must stay before the end.
    ((f64::from(end) / f64::from(sim.step_size())).ceil() as u64).saturating_sub(1)
}

/// The median of `runs` (the mean of the middle two for an even count); `None` if empty.
pub(crate) fn median(runs: &[f64]) -> Option<f64> {
    let mut v = runs.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    match n {
        0 => None,
        _ if n % 2 == 1 => Some(v[n / 2]),
        _ => Some(0.5 * (v[n / 2 - 1] + v[n / 2])),
    }
}

#[cfg(test)]
mod tests {
    use super::median;

    #[test]
    fn median_of_odd_even_and_empty_runs() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), Some(2.0));
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), Some(2.5));
        assert_eq!(median(&[]), None);
    }
}
