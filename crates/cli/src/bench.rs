//! `exploder bench`: CPU and GPU fragment-steps per second on a synthetic scene, in the
//! same process.

use std::time::Instant;

use exploder_sim::synthetic::bench_simulation;

use crate::engine::{Engine, EngineKind, UsageError, open_gpu};

/// Arguments of `exploder bench`.
#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Number of fragments.
    #[arg(long, default_value_t = 1_000_000)]
    pub fragments: usize,
    /// Number of bombs, all active for the whole run.
    #[arg(long, default_value_t = 2)]
    pub bombs: usize,
    /// RK4 steps to time on each engine.
    #[arg(long, default_value_t = 20)]
    pub steps: u64,
    /// Graphics backend for the GPU engine: vulkan, gl, metal or dx12.
    #[arg(long)]
    pub backend: Option<String>,
    /// Skip the CPU engine (for very large GPU runs).
    #[arg(long)]
    pub gpu_only: bool,
    /// Print the result as one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Runs the benchmark and prints the figures.
pub fn run(args: &BenchArgs) -> anyhow::Result<()> {
    if args.fragments == 0 || args.steps == 0 {
        return Err(UsageError("--fragments and --steps must be ≥ 1".into()).into());
    }
    let sim = bench_simulation(args.fragments, args.bombs);
    let work = args.fragments as f64 * args.steps as f64;

    let cpu_rate = if args.gpu_only {
        None
    } else {
        let mut cpu = sim.clone();
        cpu.step(); // warm the caches and the thread pool
        let t = Instant::now();
        cpu.run_steps(args.steps);
        Some(work / t.elapsed().as_secs_f64())
    };

    let ctx = open_gpu(EngineKind::Auto, args.backend.as_deref())?;
    let (gpu_rate, adapter) = match ctx {
        Some(ctx) => {
            let mut gpu = Engine::with_context(Some(ctx), &sim)?;
            // The first step compiles pipelines and finishes the upload: not timed.
            gpu.run_steps(1)?;
            gpu.finish()?;
            let t = Instant::now();
            gpu.run_steps(args.steps)?;
            gpu.finish()?;
            let rate = work / t.elapsed().as_secs_f64();
            (Some(rate), gpu.adapter().cloned())
        }
        None => (None, None),
    };
    let ratio = match (cpu_rate, gpu_rate) {
        (Some(c), Some(g)) => Some(g / c),
        _ => None,
    };
    if args.json {
        let obj = serde_json::json!({
            "fragments": args.fragments,
            "bombs": args.bombs,
            "steps": args.steps,
            "cpu_fragment_steps_per_second": cpu_rate,
            "gpu_fragment_steps_per_second": gpu_rate,
            "ratio": ratio,
            "adapter": adapter.as_ref().map(|a| a.name.clone()),
            "backend": adapter.as_ref().map(|a| a.backend.clone()),
            "cpu_threads": rayon::current_num_threads(),
        });
        println!("{obj}");
    } else {
        let m = |r: Option<f64>| r.map_or("-".to_string(), |r| format!("{:.1} M", r / 1e6));
        println!("fragments   {}", args.fragments);
        println!("bombs       {} (active throughout)", args.bombs);
        println!("steps       {}", args.steps);
        println!(
            "cpu         {} fragment-steps/s ({} threads)",
            m(cpu_rate),
            rayon::current_num_threads()
        );
        println!("gpu         {} fragment-steps/s", m(gpu_rate));
        if let Some(r) = ratio {
            println!("gpu / cpu   {r:.2}×");
        }
        match &adapter {
            Some(a) => println!("adapter     {} ({}, {})", a.name, a.backend, a.device_type),
            None => println!("adapter     none"),
        }
    }
    Ok(())
}
