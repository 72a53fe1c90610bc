//! `exploder simulate SCENE`: run a scene and print a summary.

use std::path::{Path, PathBuf};
use std::time::Instant;

use exploder_engine::Engine;
use exploder_sim::LoadedScene;

use crate::engine_args::{BackendArgs, EngineArgs};
use crate::usage::UsageError;

/// Arguments of `exploder simulate`.
#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    /// Scene file (.toml).
    pub scene: PathBuf,
    /// Simulate up to this time in seconds (default: the scene's duration).
    #[arg(long, value_name = "SECONDS")]
    pub until: Option<f32>,
    /// `--engine`.
    #[command(flatten)]
    pub engine: EngineArgs,
    /// `--backend`.
    #[command(flatten)]
    pub backend: BackendArgs,
    /// Write the fragments at the final time as OBJ (3 `v` + 1 `f` per fragment).
    #[arg(long, value_name = "FILE")]
    pub dump_obj: Option<PathBuf>,
    /// Print the summary as one JSON object.
    #[arg(long)]
    pub json: bool,
    /// How meshes are read (`--allow-outside-paths`).
    #[command(flatten)]
    pub load: crate::load_args::LoadArgs,
}

/// Runs the scene and prints the summary.
pub fn run(args: &SimulateArgs) -> anyhow::Result<()> {
    let loaded = LoadedScene::load(&args.scene)?;
    let until = args.until.unwrap_or(loaded.scene.simulation.duration);
    if !until.is_finite() || until < 0.0 {
        return Err(UsageError(format!(
            "--until: must be a time ≥ 0 in seconds, got {until}"
        ))
        .into());
    }
    let built = loaded.build_with(&args.load.options())?;
    crate::load_args::print_warnings(&built.report);
    let steps = loaded.scene.steps_until(until);
    let mut engine = args.engine.open(&args.backend, &built.simulation)?;
    let fragments = built.simulation.fragments.len();
    let start = Instant::now();
    engine.run_steps(steps)?;
    engine.finish()?;
    let wall = start.elapsed().as_secs_f64();
    let spawned = engine.spawned_bomb_count()?;
    let capped = engine.capped_spin_steps()?;
    note_grid_fallbacks(&engine)?;
    if let Some(path) = &args.dump_obj {
        dump_obj(&mut engine, path, &args.scene)?;
    }
    let rate = if wall > 0.0 {
        (fragments as f64 * steps as f64) / wall
    } else {
        0.0
    };
    let sim_time = steps as f32 * built.simulation.step_size();
    if args.json {
        let mut obj = serde_json::json!({
            "scene": args.scene.display().to_string(),
            "fragments": fragments,
            "bombs": built.simulation.given_bombs().len(),
            "spawned_bombs": spawned,
            "steps": steps,
            "sim_time": sim_time,
            "wall_seconds": wall,
            "fragment_steps_per_second": rate,
            "capped_spin_steps": capped,
            "engine": engine.name(),
        });
        if let Some(a) = engine.adapter() {
            obj["adapter"] = a.name.clone().into();
            obj["backend"] = a.backend.clone().into();
        }
        outln!("{obj}");
    } else {
        outln!("scene       {}", args.scene.display());
        match engine.adapter() {
            Some(a) => outln!(
                "engine      gpu ({} via {}, {})",
                a.name,
                a.backend,
                a.device_type
            ),
            None => outln!("engine      cpu ({} threads)", rayon::current_num_threads()),
        }
        outln!("fragments   {fragments}");
        outln!(
            "bombs       {} given, {spawned} spawned",
            built.simulation.given_bombs().len()
        );
        outln!(
            "steps       {steps} (h = 1/{} s)",
            loaded.scene.simulation.fps * loaded.scene.simulation.substeps as f32
        );
        outln!("sim time    {sim_time:.3} s");
        outln!("wall time   {wall:.3} s");
        outln!("speed       {:.1} M fragment-steps/s", rate / 1e6);
        if built.simulation.physics().rotation {
            outln!(
                "spin cap    {capped} times capped at {} rad/s (steps and ground impulses)",
                built
                    .simulation
                    .physics()
                    .spin_cap(built.simulation.step_size())
            );
        }
        if let Some(p) = &args.dump_obj {
            outln!("obj         {}", p.display());
        }
    }
    Ok(())
}

/// Writes the engine's current (rotated) fragments to `path` (`--dump-obj`).
fn dump_obj(engine: &mut Engine, path: &Path, scene: &Path) -> anyhow::Result<()> {
    let name = engine.name();
    let sim = engine.download()?;
    let header = format!(
        "exploder simulate {} at t = {} s ({name} engine)",
        scene.display(),
        sim.time()
    );
    let notes = crate::obj_dump::collider_comments(sim.colliders(), sim.time());
    crate::obj_dump::write_obj(path, &sim.fragments, &header, &notes)?;
    Ok(())
}

/// On the GPU engine, a note on stderr when some ball steps summed every pushing bomb
/// because their reach grid would not fit the GPU's buffers (the same result, slower).
pub(crate) fn note_grid_fallbacks(engine: &Engine) -> anyhow::Result<()> {
    let Some((_, gpu)) = engine.gpu() else {
        return Ok(());
    };
    let n = gpu.grid_fallback_steps()?;
    if n > 0 {
        eprintln!(
            "note: {n} ball steps summed every pushing bomb on the GPU: their reach grid \
             would not fit its buffers (the same result, slower; many `expansion = inf` \
             bombs in a ball scene do this)"
        );
    }
    Ok(())
}
