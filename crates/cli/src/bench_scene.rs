//! `exploder bench --scene FILE`: both engines on a scene file, whole runs from time 0,
//! in the same process, plus how many bomb terms a fragment-step sums and how many of
//! them are non-zero (counted in a separate untimed CPU run).

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use exploder_engine::Engine;
use exploder_gpu::{AdapterSummary, GpuContext};
use exploder_sim::term_counts::TermCounts;
use exploder_sim::{LoadedScene, Simulation};

use crate::bench::{BenchArgs, gpu_context, median, print_adapter};

/// Runs the scene benchmark and prints the figures.
pub fn run(args: &BenchArgs, scene: &Path) -> anyhow::Result<()> {
    let loaded = LoadedScene::load(scene)?;
    let built = loaded.build_with(&args.load.options())?;
    let mut sim = built.simulation;
    sim.set_cull(!args.no_cull);
    let steps = args
        .steps
        .unwrap_or_else(|| loaded.scene.steps_until(loaded.scene.simulation.duration));
    let repeat = args.repeat.unwrap_or(1);
    let ctx = gpu_context(args)?;
    let runs = timed_runs(args, &sim, ctx.as_ref(), steps, repeat)?;
    let figures = Figures {
        scene,
        fragments: sim.fragments.len(),
        given: loaded.scene.bombs.len(),
        physics: if sim.physics().is_paper() {
            "paper"
        } else {
            "rigid"
        },
        steps,
        repeat,
        cull: !args.no_cull,
        adapter: ctx.as_ref().map(|c| c.summary.clone()),
        counts: count_terms(sim, steps),
        runs,
    };
    if args.json {
        outln!("{}", figures.json());
    } else {
        figures.print_text();
    }
    Ok(())
}

/// Wall times of the whole runs, per engine, the bombs the last run spawned, the
/// GPU's ball steps that could not cull (`GpuSimulation::grid_fallback_steps`) and each
/// engine's count of capped spins (docs/model.md §5.6).
struct Runs {
    cpu: Vec<f64>,
    gpu: Vec<f64>,
    spawned: usize,
    gpu_fallbacks: Option<u32>,
    cpu_capped: Option<u64>,
    gpu_capped: Option<u64>,
    /// The collider passes' fragment-tests and BVH nodes visited on the CPU
    /// (`PassCounts`), and the GPU's nodes visited; `None` without colliders.
    cpu_collider: Option<(u64, u64)>,
    gpu_nodes: Option<u64>,
}

/// `repeat` runs of `steps` steps per engine, taking turns (the GPU's pipelines
/// compiled first, untimed).
fn timed_runs(
    args: &BenchArgs,
    sim: &Simulation,
    ctx: Option<&Arc<GpuContext>>,
    steps: u64,
    repeat: usize,
) -> anyhow::Result<Runs> {
    if let Some(ctx) = ctx {
        let mut warm = Engine::with_context(Some(ctx.clone()), sim)?;
        warm.run_steps(1)?;
        warm.finish()?;
    }
    let mut runs = Runs {
        cpu: Vec::new(),
        gpu: Vec::new(),
        spawned: 0,
        gpu_fallbacks: None,
        cpu_capped: None,
        gpu_capped: None,
        cpu_collider: None,
        gpu_nodes: None,
    };
    let colliders = !sim.colliders().is_empty();
    for _ in 0..repeat {
        if !args.gpu_only {
            let mut cpu = Engine::cpu_engine(sim.clone());
            let t = Instant::now();
            cpu.run_steps(steps)?;
            runs.cpu.push(t.elapsed().as_secs_f64());
            runs.spawned = cpu.spawned_bomb_count()?;
            runs.cpu_capped = Some(cpu.capped_spin_steps()?);
            let c = cpu.cpu().collider_counts();
            runs.cpu_collider = colliders.then_some((c.tests, c.nodes));
        }
        if let Some(ctx) = ctx {
            let mut gpu = Engine::with_context(Some(ctx.clone()), sim)?;
            let t = Instant::now();
            gpu.run_steps(steps)?;
            gpu.finish()?;
            runs.gpu.push(t.elapsed().as_secs_f64());
            runs.spawned = gpu.spawned_bomb_count()?;
            runs.gpu_capped = Some(gpu.capped_spin_steps()?);
            if colliders {
                runs.gpu_nodes = Some(gpu.collider_nodes_visited()?);
            }
            runs.gpu_fallbacks = gpu
                .gpu()
                .map(|(_, g)| g.grid_fallback_steps())
                .transpose()?;
        }
    }
    Ok(runs)
}

/// Everything the benchmark reports.
struct Figures<'a> {
    scene: &'a Path,
    fragments: usize,
    given: usize,
    physics: &'static str,
    steps: u64,
    repeat: usize,
    cull: bool,
    adapter: Option<AdapterSummary>,
    counts: TermCounts,
    runs: Runs,
}

impl Figures<'_> {
    fn work(&self) -> f64 {
        self.fragments as f64 * self.steps as f64
    }

    fn ratio(&self) -> Option<f64> {
        Some(median(&self.runs.cpu)? / median(&self.runs.gpu)?)
    }

    fn json(&self) -> serde_json::Value {
        let work = self.work();
        let (cpu_wall, gpu_wall) = (median(&self.runs.cpu), median(&self.runs.gpu));
        let rate = |w: Option<f64>| w.map(|w| work / w);
        let adapter = self.adapter.as_ref();
        serde_json::json!({
            "scene": self.scene.display().to_string(),
            "fragments": self.fragments,
            "bombs": self.given,
            "spawned_bombs": self.runs.spawned,
            "physics": self.physics,
            "steps": self.steps,
            "cull": self.cull,
            "cpu_fragment_steps_per_second": rate(cpu_wall),
            "gpu_fragment_steps_per_second": rate(gpu_wall),
            "ratio": self.ratio(),
            "cpu_wall_seconds": cpu_wall,
            "gpu_wall_seconds": gpu_wall,
            "adapter": adapter.map(|a| a.name.clone()),
            "backend": adapter.map(|a| a.backend.clone()),
            "cpu_threads": rayon::current_num_threads(),
            "repeat": self.repeat,
            "cpu_runs": self.runs.cpu.iter().map(|w| work / w).collect::<Vec<_>>(),
            "gpu_runs": self.runs.gpu.iter().map(|w| work / w).collect::<Vec<_>>(),
            "bombs_summed_per_fragment_step": self.counts.summed_per_fragment_step(),
            "bombs_nonzero_per_fragment_step": self.counts.nonzero_per_fragment_step(),
            "gpu_grid_fallback_steps": self.runs.gpu_fallbacks,
            "capped_spin_steps": self.runs.cpu_capped.or(self.runs.gpu_capped),
            "gpu_capped_spin_steps": self.runs.gpu_capped,
            "collider_tests": self.runs.cpu_collider.map(|c| c.0),
            "cpu_collider_nodes_per_test": self.nodes_per_test(self.runs.cpu_collider.map(|c| c.1)),
            "gpu_collider_nodes_per_test": self.nodes_per_test(self.runs.gpu_nodes),
            "cpu_collider_tests_per_second": self.tests_per_second(cpu_wall),
            "gpu_collider_tests_per_second": self.tests_per_second(gpu_wall),
        })
    }

    /// `nodes` over the collider tests (the same on both engines: the same hits).
    fn nodes_per_test(&self, nodes: Option<u64>) -> Option<f64> {
        let (tests, _) = self.runs.cpu_collider?;
        Some(nodes? as f64 / tests.max(1) as f64)
    }

    /// Collider tests per second of a whole run of wall time `wall`.
    fn tests_per_second(&self, wall: Option<f64>) -> Option<f64> {
        Some(self.runs.cpu_collider?.0 as f64 / wall?)
    }

    /// The collider passes' line: tests, nodes per test and tests/s, CPU and GPU.
    fn print_colliders(&self) {
        let Some((tests, _)) = self.runs.cpu_collider else {
            return;
        };
        let dash = || "-".to_string();
        let per = |n| {
            self.nodes_per_test(n)
                .map_or_else(dash, |v| format!("{v:.2}"))
        };
        let rate = |w| {
            self.tests_per_second(w)
                .map_or_else(dash, |r| format!("{:.2} M", r / 1e6))
        };
        outln!(
            "colliders   {tests} tests; BVH nodes per test cpu {}, gpu {}; tests/s over the run cpu {}, gpu {}",
            per(self.runs.cpu_collider.map(|c| c.1)),
            per(self.runs.gpu_nodes),
            rate(median(&self.runs.cpu)),
            rate(median(&self.runs.gpu)),
        );
    }

    fn print_text(&self) {
        let work = self.work();
        let s = |w: Option<f64>| {
            w.map_or("-".to_string(), |w| {
                format!("{w:.2} s ({:.2} M fragment-steps/s)", work / w / 1e6)
            })
        };
        outln!("scene       {}", self.scene.display());
        outln!("fragments   {}", self.fragments);
        outln!(
            "bombs       {} given, {} spawned",
            self.given,
            self.runs.spawned
        );
        outln!("physics     {}", self.physics);
        outln!(
            "steps       {} per run, median of {} runs",
            self.steps,
            self.repeat
        );
        outln!(
            "cpu         {} ({} threads)",
            s(median(&self.runs.cpu)),
            rayon::current_num_threads()
        );
        outln!("gpu         {}", s(median(&self.runs.gpu)));
        if let Some(r) = self.ratio() {
            outln!("gpu / cpu   {r:.2}×");
        }
        outln!(
            "bomb terms  {:.1} summed, {:.1} non-zero per fragment-step{}",
            self.counts.summed_per_fragment_step(),
            self.counts.nonzero_per_fragment_step(),
            if self.cull { "" } else { " (culling off)" }
        );
        if let Some(n) = self.runs.cpu_capped.or(self.runs.gpu_capped) {
            outln!("spin cap    {n} times capped (steps and ground impulses)");
        }
        self.print_colliders();
        print_adapter(self.adapter.as_ref());
    }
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
