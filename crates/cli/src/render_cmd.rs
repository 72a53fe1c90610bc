//! `exploder render SCENE`: headless frames to PNG (and a GIF). The arguments are
//! resolved here; the frame loop, file names, atomic writes, the overwrite and resume
//! rules and the frame cap are `exploder_render::frame_loop`'s. SIGINT and SIGTERM stop
//! the run cleanly (exit code 130 or 143, see [`Interrupted`]).

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use exploder_engine::Engine;
use exploder_gpu::GpuContext;
use exploder_render::frame_loop::{
    DEFAULT_MAX_FRAMES, Existing, FrameJob, FrameLoopError, FrameProgress, Interrupt, Rendered,
    check_outputs, render_frames,
};
use exploder_render::sink::GifOptions;
use exploder_render::{MotionBlur, View};
use exploder_sim::LoadedScene;
use exploder_sim::scene::BuiltScene;
use exploder_sim::scene::MAX_MOTION_BLUR_SAMPLES;
use indicatif::ProgressBar;

use crate::engine_args::{BackendArgs, EngineArgs};
use crate::frames::{FrameRangeArgs, TimingArgs, progress_bar};
use crate::usage::UsageError;

/// Widest GIF written; frames are shrunk by an integer factor to fit.
const GIF_MAX_WIDTH: usize = 480;

/// Arguments of `exploder render` (also flattened into `exploder wedge`).
#[derive(clap::Args, Debug, Clone)]
#[command(
    // The renderer shares the engine's adapter, and the CPU engine the rasteriser's cores.
    mut_arg("engine", |a| a.help(
        "Which engine runs the simulation (auto: the GPU engine on a hardware GPU, the \
         CPU engine on a software adapter, which shares the cores with the rasteriser)"
    )),
    mut_arg("backend", |a| a.help(
        "Graphics backend: vulkan, gl, metal or dx12 (default: WGPU_BACKEND, else the best)"
    )),
)]
pub struct RenderArgs {
    /// Scene file (.toml).
    pub scene: PathBuf,
    /// Folder for the frames (default: out/<scene file stem>/).
    #[arg(short = 'o', long = "out", value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// `--frames`, `--duration`, `--fps`.
    #[command(flatten)]
    pub timing: TimingArgs,
    /// Image size, e.g. 1280x720 (default: the scene's [render] size).
    #[arg(long, value_name = "WxH")]
    pub size: Option<String>,
    /// `--engine`.
    #[command(flatten)]
    pub engine: EngineArgs,
    /// Multisample anti-aliasing: 4 (default, when the adapter supports it) or 1 (off;
    /// much faster on software rasterisers).
    #[arg(long, value_name = "N", default_value_t = 4, value_parser = parse_samples)]
    pub samples: u32,
    /// Also write an animated GIF (at most 25 frames/s and 480 pixels wide).
    #[arg(long, value_name = "FILE")]
    pub gif: Option<PathBuf>,
    /// Replace frames (and the GIF) that already exist.
    #[arg(long, conflicts_with = "resume")]
    pub overwrite: bool,
    /// Finish an interrupted run: keep the frames that exist and decode as PNGs of this
    /// size, render the others (replacing broken ones) and rebuild the GIF from all of
    /// them. The result is the same bytes as one uninterrupted run.
    #[arg(long)]
    pub resume: bool,
    /// Refuse to start a run of more frames than this (the whole run's, also when
    /// rendering a chunk of it).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_FRAMES)]
    pub max_frames: u64,
    /// Which frames of the run to render (a render farm's chunk; no --gif).
    #[command(flatten)]
    pub range: FrameRangeArgs,
    /// Print where the time went: simulate, render, readback, encode.
    #[arg(long)]
    pub profile: bool,
    /// Motion blur: average N sub-frames over the shutter into each frame (0 or 1: off;
    /// at most 64). Default: the scene's [render] motion_blur_samples.
    #[arg(long, value_name = "N", value_parser = parse_motion_blur)]
    pub motion_blur: Option<u32>,
    /// `--backend` (also the renderer's).
    #[command(flatten)]
    pub backend: BackendArgs,
    /// How meshes are read (`--allow-outside-paths`).
    #[command(flatten)]
    pub load: crate::load_args::LoadArgs,
}

/// Parses `--samples`: 1 or 4.
fn parse_samples(s: &str) -> Result<u32, String> {
    match s.trim() {
        "1" => Ok(1),
        "4" => Ok(4),
        _ => Err(format!("expected 1 or 4, got {s:?}")),
    }
}

/// Parses `--motion-blur`: 0 to [`MAX_MOTION_BLUR_SAMPLES`].
fn parse_motion_blur(s: &str) -> Result<u32, String> {
    match s.trim().parse::<u32>() {
        Ok(n) if n <= MAX_MOTION_BLUR_SAMPLES => Ok(n),
        _ => Err(format!(
            "expected a number of sub-frames from 0 to {MAX_MOTION_BLUR_SAMPLES} (0 or 1: off), got {s:?}"
        )),
    }
}

/// Parses `WxH` (also `W×H`).
pub fn parse_size(s: &str) -> Result<(u32, u32), UsageError> {
    let bad = || {
        UsageError(format!(
            "--size: expected WIDTHxHEIGHT such as 1280x720, got {s:?}"
        ))
    };
    let (w, h) = s.split_once(['x', 'X', '×']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        return Err(UsageError(format!(
            "--size: each side must be 1 to 16384 pixels, got {s:?}"
        )));
    }
    Ok((w, h))
}

/// What to render: resolved from the arguments and the scene.
pub(crate) struct Plan {
    pub(crate) dir: PathBuf,
    /// The frames this call renders (of a run of `--frames`/`--duration`).
    pub(crate) range: std::ops::Range<u64>,
    fps: f32,
    width: u32,
    height: u32,
}

impl Plan {
    /// Frames this call renders.
    pub(crate) fn count(&self) -> u64 {
        self.range.end - self.range.start
    }

    /// Image size in pixels.
    pub(crate) fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }
}

fn plan(args: &RenderArgs, loaded: &LoadedScene) -> anyhow::Result<Plan> {
    let scene = &loaded.scene;
    let (fps, range) = args
        .timing
        .resolve(scene, &args.range, args.max_frames, "render")?;
    if args.range.is_set() && args.gif.is_some() {
        return Err(UsageError(
            "--gif: a GIF needs the whole run, not a chunk of frames (--start-frame, \
             --end-frame); make it from the whole run's frames"
                .into(),
        )
        .into());
    }
    let render = scene.render.clone().unwrap_or_default();
    let (width, height) = match &args.size {
        Some(s) => parse_size(s)?,
        None => (render.width, render.height),
    };
    let dir = match &args.out {
        Some(d) => d.clone(),
        None => {
            let stem = loaded
                .path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "scene".into());
            PathBuf::from("out").join(stem)
        }
    };
    Ok(Plan {
        dir,
        range,
        fps,
        width,
        height,
    })
}

/// The frame loop's error, with the overwrite refusal as a usage error (exit code 2).
pub(crate) fn loop_error(e: FrameLoopError) -> anyhow::Error {
    match e {
        FrameLoopError::Exists { .. } => {
            UsageError(format!("{e}; pass --overwrite to replace it")).into()
        }
        e => e.into(),
    }
}

/// A run stopped by SIGINT or SIGTERM: what it left, and the exit code 128 + the
/// signal's number (130, 143) that [`crate::main`] returns.
#[derive(Debug, thiserror::Error)]
#[error(
    "stopped by {}: {written} of {total} frames written in {}{}; `exploder {command} \
     --resume` with the same arguments renders the rest",
    Interrupt::name(*signal),
    dir.display(),
    match kept {
        0 => String::new(),
        n => format!(" and {n} kept from before"),
    }
)]
pub struct Interrupted {
    /// The signal's number.
    pub signal: i32,
    /// Frames this run wrote.
    pub written: u64,
    /// Frames kept from an earlier run (`--resume`).
    pub kept: u64,
    /// Frames of the whole run.
    pub total: u64,
    /// The output folder.
    pub dir: PathBuf,
    /// The subcommand to resume with: `render`, or `wedge` for one of its variants.
    pub command: &'static str,
}

impl Interrupted {
    /// The process's exit code.
    pub fn exit_code(&self) -> u8 {
        Interrupt::exit_code(self.signal)
    }
}

/// The progress bar as the frame loop's progress, `offset` frames on (a wedge's bar
/// runs over all its renders); a signal cancels the loop.
pub(crate) struct Bar {
    pub(crate) bar: ProgressBar,
    pub(crate) interrupt: Interrupt,
    pub(crate) offset: u64,
    /// The subcommand that runs the loop (named in [`Interrupted`]).
    pub(crate) command: &'static str,
}

impl FrameProgress for Bar {
    fn frame_done(&mut self, done: u64, _total: u64) {
        self.bar.set_position(self.offset + done);
    }

    fn cancelled(&self) -> bool {
        self.interrupt.stopped()
    }
}

/// What the frame loop does with existing outputs.
pub(crate) fn existing(args: &RenderArgs) -> Existing {
    match (args.resume, args.overwrite) {
        (true, _) => Existing::Resume,
        (false, true) => Existing::Replace,
        (false, false) => Existing::Refuse,
    }
}

/// A render's scene and plan, its outputs checked (nothing written yet).
pub(crate) struct Prepared {
    pub(crate) loaded: LoadedScene,
    pub(crate) plan: Plan,
}

/// Loads the scene and resolves the plan; existing outputs are refused here, before
/// the mesh is built (the frame loop checks again before it renders).
pub(crate) fn prepare(args: &RenderArgs) -> anyhow::Result<Prepared> {
    prepare_loaded(args, LoadedScene::load(&args.scene)?)
}

/// [`prepare`] of a scene already loaded (`args.scene` is not read).
pub(crate) fn prepare_loaded(args: &RenderArgs, loaded: LoadedScene) -> anyhow::Result<Prepared> {
    let plan = plan(args, &loaded)?;
    check_outputs(
        &plan.dir,
        plan.range.clone(),
        args.gif.as_deref(),
        existing(args),
    )
    .map_err(loop_error)?;
    Ok(Prepared { loaded, plan })
}

/// Builds the prepared scene's mesh and simulation (warnings printed).
pub(crate) fn build(args: &RenderArgs, p: &Prepared) -> anyhow::Result<BuiltScene> {
    let built = p.loaded.build_with(&args.load.options())?;
    crate::load_args::print_warnings(&built.report);
    Ok(built)
}

/// The renderer's GPU context (also the GPU engine's).
pub(crate) fn open_context(args: &RenderArgs) -> anyhow::Result<Arc<GpuContext>> {
    Ok(Arc::new(
        GpuContext::new(args.backend.choice()?).context("the renderer needs a GPU adapter")?,
    ))
}

/// Opens the engine on `ctx` and runs the frame loop over the prepared plan. A signal
/// ends it with [`Interrupted`]; the device is then left undropped, since dropping it
/// would first wait for frames still rendering on it, which nobody will read.
pub(crate) fn render_built(
    args: &RenderArgs,
    p: &Prepared,
    built: &BuiltScene,
    ctx: &Arc<GpuContext>,
    bar: &mut Bar,
) -> anyhow::Result<(Engine, Rendered)> {
    let (loaded, plan) = (&p.loaded, &p.plan);
    let (interrupt, command) = (bar.interrupt.clone(), bar.command);
    let stopped = |written, kept| {
        interrupt.signal().map(|signal| Interrupted {
            signal,
            written,
            kept,
            total: plan.count(),
            dir: plan.dir.clone(),
            command,
        })
    };
    let mut engine = args.engine.open_on(ctx, &built.simulation)?;
    if let Some(i) = stopped(0, 0) {
        return Err(i.into());
    }
    let blur = MotionBlur::of_scene(&loaded.scene);
    let job = FrameJob {
        dir: plan.dir.clone(),
        frames: plan.range.end,
        first: plan.range.start,
        fps: plan.fps,
        scene: loaded.scene.clone(),
        size: (plan.width, plan.height),
        samples: args.samples,
        view: View::for_built(&loaded.scene, built, plan.width as f32 / plan.height as f32),
        gif: args
            .gif
            .as_ref()
            .map(|g| GifOptions::for_fps(g.clone(), plan.fps, GIF_MAX_WIDTH as u32)),
        existing: existing(args),
        max_frames: args.max_frames,
        profile: args.profile,
        motion_blur: MotionBlur {
            samples: args.motion_blur.unwrap_or(blur.samples),
            ..blur
        },
    };
    let rendered = render_frames(ctx, &mut engine, &job, bar).map_err(loop_error)?;
    if rendered.cancelled
        && let Some(i) = stopped(rendered.frames, rendered.kept)
    {
        // The files are all closed.
        std::mem::forget(engine);
        std::mem::forget(Arc::clone(ctx));
        return Err(i.into());
    }
    Ok((engine, rendered))
}

/// Runs the command.
pub fn run(args: &RenderArgs) -> anyhow::Result<()> {
    let start = Instant::now();
    // From here on a signal is a request to stop: nothing is written before the frame
    // loop, which stops within a frame; the setup before it is checked between steps.
    let interrupt = Interrupt::install().context("cannot install the signal handlers")?;
    let prepared = prepare(args)?;
    let built = build(args, &prepared)?;
    let ctx = open_context(args)?;
    let mut bar = Bar {
        bar: progress_bar(prepared.plan.count(), "frames"),
        interrupt,
        offset: 0,
        command: "render",
    };
    let result = render_built(args, &prepared, &built, &ctx, &mut bar);
    bar.bar.finish_and_clear();
    let (engine, rendered) = result?;
    let setup = start.elapsed().saturating_sub(rendered.wall);
    print_summary(
        args,
        &prepared.plan,
        &built.simulation,
        &engine,
        &ctx,
        &rendered,
        setup,
    );
    crate::simulate::note_grid_fallbacks(&engine)
}

fn print_summary(
    args: &RenderArgs,
    plan: &Plan,
    sim: &exploder_sim::Simulation,
    engine: &Engine,
    ctx: &GpuContext,
    r: &Rendered,
    setup: Duration,
) {
    let adapter = &ctx.summary;
    let secs = r.wall.as_secs_f64();
    outln!(
        "rendered    {} frames of {}×{} ({}× MSAA) to {}{}",
        r.frames,
        plan.width,
        plan.height,
        r.samples,
        plan.dir.display(),
        match r.kept {
            0 => String::new(),
            n => format!(" ({n} complete frames kept)"),
        }
    );
    if let Some(g) = &args.gif {
        outln!("gif         {}", g.display());
    }
    outln!("fragments   {}", sim.fragments.len());
    outln!("engine      {}", engine.name());
    outln!(
        "adapter     {} ({}, {})",
        adapter.name,
        adapter.backend,
        adapter.device_type
    );
    outln!(
        "wall time   {secs:.2} s ({:.1} frames/s; setup {:.2} s before)",
        plan.count() as f64 / secs.max(1e-9),
        setup.as_secs_f64()
    );
    if args.profile {
        print_profile(r, plan.count());
        outln!(
            "  drawn     {} images for {} frames (motion blur: each frame's distinct sub-frames)",
            r.drawn,
            r.frames
        );
    }
}

pub(crate) fn print_profile(r: &Rendered, frames: u64) {
    let (p, s, wall) = (&r.profile, &r.sink, r.wall);
    let per = |d: Duration| d.as_secs_f64() * 1000.0 / frames.max(1) as f64;
    let share = |d: Duration| 100.0 * d.as_secs_f64() / wall.as_secs_f64().max(1e-9);
    outln!("profile     (ms per frame, share of wall time)");
    outln!(
        "  simulate  {:7.2} ms  {:5.1} %  (while the previous frame renders; GPU engine waited for)",
        per(p.simulate),
        share(p.simulate)
    );
    outln!(
        "  render    {:7.2} ms  {:5.1} %  (upload, encode, submit: the driver may wait for the previous frame)",
        per(p.render),
        share(p.render)
    );
    outln!(
        "  readback  {:7.2} ms  {:5.1} %  (waiting for the GPU, unpadding)",
        per(p.readback),
        share(p.readback)
    );
    outln!(
        "  queue     {:7.2} ms  {:5.1} %  (waiting for a free encoder)",
        per(s.blocked),
        share(s.blocked)
    );
    outln!(
        "  encode    {:7.2} ms  on {} threads in parallel (PNG{})",
        per(s.encode),
        s.threads,
        if s.gif > Duration::ZERO {
            format!("; GIF {:.2} ms on its own thread", per(s.gif))
        } else {
            String::new()
        }
    );
}
