//! `exploder bench --scene FILE`: both engines on a scene file, whole runs from time 0,
//! in the same process, plus how many bomb terms a fragment-step sums and how many of
//! them are non-zero (counted in a separate untimed CPU run).

use std::path::Path;
use std::time::Instant;

use exploder_engine::{Engine, open_context};
use exploder_sim::term_counts::TermCounts;
use exploder_sim::{LoadedScene, Simulation};

use crate::bench::{BenchArgs, gpu_kind, median, print_adapter};
use crate::usage::backend_choice;

/// Runs the scene benchmark and prints the figures.
pub fn run(args: &BenchArgs, scene: &Path) -> anyhow::Result<()> {
    let loaded = LoadedScene::load(scene)?;
    let built = loaded.build_with(&args.load.options())?;
    let mut sim = built.simulation;
    sim.set_cull(!args.no_cull);
    let physics = if sim.physics().is_paper() {
        "paper"
    } else {
        "rigid"
    };
    let steps = args
        .steps
        .unwrap_or_else(|| loaded.scene.steps_until(loaded.scene.simulation.duration));
    let repeat = args.repeat.unwrap_or(1);
    let fragments = sim.fragments.len();
    let work = fragments as f64 * steps as f64;

    let choice = backend_choice(args.backend.as_deref())?;
    let ctx = match open_context(gpu_kind(args), choice) {
        Ok(ctx) => ctx,
        Err(e) => {
            eprintln!("note: timing the CPU engine only: {e}");
            None
        }
    };
    if let Some(ctx) = &ctx {
        // Compile the pipelines once, untimed.
        let mut warm = Engine::with_context(Some(ctx.clone()), &sim)?;
        warm.run_steps(1)?;
        warm.finish()?;
    }
    let (mut cpu_runs, mut gpu_runs) = (Vec::new(), Vec::new());
    let mut spawned = 0;
    for _ in 0..repeat {
        if !args.gpu_only {
            let mut cpu = Engine::cpu_engine(sim.clone());
            let t = Instant::now();
            cpu.run_steps(steps)?;
            cpu_runs.push(t.elapsed().as_secs_f64());
            spawned = cpu.spawned_bomb_count()?;
        }
        if let Some(ctx) = &ctx {
            let mut gpu = Engine::with_context(Some(ctx.clone()), &sim)?;
            let t = Instant::now();
            gpu.run_steps(steps)?;
            gpu.finish()?;
            gpu_runs.push(t.elapsed().as_secs_f64());
            spawned = gpu.spawned_bomb_count()?;
        }
    }
    let counts = count_terms(sim, steps);
    let cpu_wall = median(&cpu_runs);
    let gpu_wall = median(&gpu_runs);
    let rate = |w: Option<f64>| w.map(|w| work / w);
    let ratio = match (cpu_wall, gpu_wall) {
        (Some(c), Some(g)) => Some(c / g),
        _ => None,
    };
    let adapter = ctx.as_ref().map(|c| c.summary.clone());
    if args.json {
        let obj = serde_json::json!({
            "scene": scene.display().to_string(),
            "fragments": fragments,
            "bombs": loaded.scene.bombs.len(),
            "spawned_bombs": spawned,
            "physics": physics,
            "steps": steps,
            "cull": !args.no_cull,
            "cpu_fragment_steps_per_second": rate(cpu_wall),
            "gpu_fragment_steps_per_second": rate(gpu_wall),
            "ratio": ratio,
            "cpu_wall_seconds": cpu_wall,
            "gpu_wall_seconds": gpu_wall,
            "adapter": adapter.as_ref().map(|a| a.name.clone()),
            "backend": adapter.as_ref().map(|a| a.backend.clone()),
            "cpu_threads": rayon::current_num_threads(),
            "repeat": repeat,
            "cpu_runs": cpu_runs.iter().map(|w| work / w).collect::<Vec<_>>(),
            "gpu_runs": gpu_runs.iter().map(|w| work / w).collect::<Vec<_>>(),
            "bombs_summed_per_fragment_step": counts.summed_per_fragment_step(),
            "bombs_nonzero_per_fragment_step": counts.nonzero_per_fragment_step(),
        });
        outln!("{obj}");
        return Ok(());
    }
    let s = |w: Option<f64>| {
        w.map_or("-".to_string(), |w| {
            format!("{w:.2} s ({:.2} M fragment-steps/s)", work / w / 1e6)
        })
    };
    outln!("scene       {}", scene.display());
    outln!("fragments   {fragments}");
    outln!(
        "bombs       {} given, {spawned} spawned",
        loaded.scene.bombs.len()
    );
    outln!("physics     {physics}");
    outln!("steps       {steps} per run, median of {repeat} runs");
    outln!(
        "cpu         {} ({} threads)",
        s(cpu_wall),
        rayon::current_num_threads()
    );
    outln!("gpu         {}", s(gpu_wall));
    if let Some(r) = ratio {
        outln!("gpu / cpu   {r:.2}×");
    }
    outln!(
        "bomb terms  {:.1} summed, {:.1} non-zero per fragment-step{}",
        counts.summed_per_fragment_step(),
        counts.nonzero_per_fragment_step(),
        if args.no_cull { " (culling off)" } else { "" }
    );
    print_adapter(adapter.as_ref());
    Ok(())
}

/// The bomb terms of `steps` steps of `sim` from its start, on the CPU engine.
fn count_terms(mut sim: Simulation, steps: u64) -> TermCounts {
    let mut counts = TermCounts::default();
    for _ in 0..steps {
        counts.add(sim.next_step_term_counts());
        sim.step();
    }
    counts
}
