//! `exploder render SCENE`: headless frames to PNG (and a GIF).
//!
//! The loop keeps the GPU busy while the CPU encodes: frame `k + 1` is simulated and
//! submitted before frame `k` is read back, read-back images go through a bounded
//! queue to PNG encoder threads, and every file is written under a temporary name and
//! renamed when complete. Existing frames are refused up front unless `--overwrite`.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use exploder_gpu::{GpuContext, GpuSimulation};
use exploder_render::readback::Pending;
use exploder_render::sink::{FrameSink, GifOptions, SinkStats, existing_outputs, frame_file_name};
use exploder_render::{
    ChunkBinding, CpuFragments, Offscreen, Sphere, View, frame_spheres, supported_sample_count,
};
use exploder_sim::{Bomb, LoadedScene, Simulation};
use indicatif::{ProgressBar, ProgressStyle};

use crate::engine::{Engine, EngineKind, UsageError, backend_choice};

/// Widest GIF written; frames are shrunk by an integer factor to fit.
const GIF_MAX_WIDTH: usize = 480;
/// Frames in flight on the GPU (readback buffers).
const READBACK_SLOTS: usize = 3;

/// Arguments of `exploder render`.
#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    /// Scene file (.toml).
    pub scene: PathBuf,
    /// Folder for the frames (default: out/<scene file stem>/).
    #[arg(short = 'o', long = "out", value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Number of frames to render (frame k at time k / fps).
    #[arg(long, value_name = "N", conflicts_with = "duration")]
    pub frames: Option<u64>,
    /// Seconds to render: frames 0 ..= duration · fps (default: the scene's duration).
    #[arg(long, value_name = "SECONDS")]
    pub duration: Option<f32>,
    /// Frames per second of the output (default: the scene's fps; the simulation keeps
    /// the scene's step).
    #[arg(long, value_name = "F")]
    pub fps: Option<f32>,
    /// Image size, e.g. 1280x720 (default: the scene's [render] size).
    #[arg(long, value_name = "WxH")]
    pub size: Option<String>,
    /// Which engine runs the simulation (auto: the GPU engine on a hardware GPU, the
    /// CPU engine on a software rasteriser such as lavapipe, which is faster there).
    #[arg(long, value_enum, default_value_t = EngineKind::Auto)]
    pub engine: EngineKind,
    /// Multisample anti-aliasing: 4 (default, when the adapter supports it) or 1 (off;
    /// much faster on software rasterisers).
    #[arg(long, value_name = "N", default_value_t = 4, value_parser = parse_samples)]
    pub samples: u32,
    /// Also write an animated GIF (at most 25 frames/s and 480 pixels wide).
    #[arg(long, value_name = "FILE")]
    pub gif: Option<PathBuf>,
    /// Replace frames (and the GIF) that already exist.
    #[arg(long)]
    pub overwrite: bool,
    /// Print where the time went: simulate, render, readback, encode.
    #[arg(long)]
    pub profile: bool,
    /// Graphics backend: vulkan, gl, metal or dx12 (default: WGPU_BACKEND, else the best).
    #[arg(long)]
    pub backend: Option<String>,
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
struct Plan {
    dir: PathBuf,
    frames: u64,
    fps: f32,
    width: u32,
    height: u32,
}

fn plan(args: &RenderArgs, loaded: &LoadedScene) -> anyhow::Result<Plan> {
    let scene = &loaded.scene;
    let fps = args.fps.unwrap_or(scene.simulation.fps);
    if !fps.is_finite() || fps <= 0.0 {
        return Err(UsageError(format!("--fps: must be a positive number, got {fps}")).into());
    }
    let frames = match (args.frames, args.duration) {
        (Some(0), _) => return Err(UsageError("--frames: must be at least 1".into()).into()),
        (Some(n), _) => n,
        (None, Some(d)) if !d.is_finite() || d < 0.0 => {
            return Err(UsageError(format!(
                "--duration: must be a time ≥ 0 in seconds, got {d}"
            ))
            .into());
        }
        (None, d) => {
            (d.unwrap_or(scene.simulation.duration) as f64 * fps as f64).round() as u64 + 1
        }
    };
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
        frames,
        fps,
        width,
        height,
    })
}

/// Refuses to replace existing outputs without `--overwrite` (before anything renders).
fn check_outputs(args: &RenderArgs, plan: &Plan) -> anyhow::Result<()> {
    if args.overwrite {
        return Ok(());
    }
    let existing = existing_outputs(&plan.dir, plan.frames, args.gif.as_deref());
    if let Some(first) = existing.first() {
        let more = match existing.len() {
            1 => String::new(),
            n => format!(" (and {} more of this run's outputs)", n - 1),
        };
        return Err(UsageError(format!(
            "{}: already exists{more}; pass --overwrite to replace it",
            first.display()
        ))
        .into());
    }
    Ok(())
}

/// The fragments the renderer draws from: the GPU simulation's buffers, or uploads of
/// the CPU state.
enum Source {
    Gpu(Vec<ChunkBinding>),
    Cpu(CpuFragments),
}

/// Accumulated time per phase.
#[derive(Default)]
struct Profile {
    simulate: Duration,
    render: Duration,
    readback: Duration,
}

/// Runs the command.
pub fn run(args: &RenderArgs) -> anyhow::Result<()> {
    let start = Instant::now();
    let loaded = LoadedScene::load(&args.scene)?;
    let plan = plan(args, &loaded)?;
    check_outputs(args, &plan)?;
    let built = loaded.build_with(&args.load.options())?;
    let ctx = Arc::new(
        GpuContext::new(backend_choice(args.backend.as_deref())?)
            .context("the renderer needs a GPU adapter")?,
    );
    let kind = match args.engine {
        EngineKind::Cpu => None,
        EngineKind::Auto if ctx.summary.is_software() => None,
        EngineKind::Gpu | EngineKind::Auto => Some(ctx.clone()),
    };
    let mut engine = Engine::with_context(kind, &built.simulation)?;
    std::fs::create_dir_all(&plan.dir)
        .with_context(|| format!("{}: cannot create the folder", plan.dir.display()))?;

    let bounds = built.mesh.bounds();
    let view = View::for_scene(
        &loaded.scene,
        bounds,
        plan.width as f32 / plan.height as f32,
    );
    let samples = args.samples.min(supported_sample_count(&ctx.adapter));
    let mut off = Offscreen::with_samples(
        &ctx.device,
        samples,
        plan.width,
        plan.height,
        view,
        READBACK_SLOTS,
    )?;
    let source = match engine.gpu() {
        Some((_, g)) => Source::Gpu(gpu_bindings(&ctx, &off, g)),
        None => Source::Cpu(CpuFragments::new(
            &ctx.device,
            &off.renderer,
            &engine.cpu().fragments,
        )),
    };
    let threads = std::thread::available_parallelism()
        .map_or(2, |n| n.get())
        .clamp(1, 8);
    let gif = args
        .gif
        .as_ref()
        .map(|p| GifOptions::for_fps(p.clone(), plan.fps, GIF_MAX_WIDTH as u32));
    let mut sink = FrameSink::new(threads, threads * 2, gif)?;
    let setup = start.elapsed();

    let bar = progress_bar(plan.frames);
    let loop_start = Instant::now();
    let mut frames = Frames {
        ctx: &ctx,
        loaded: &loaded,
        plan: &plan,
        given: built.simulation.given_bombs().to_vec(),
        has_ball: built.simulation.ball().is_some(),
        profile: args.profile,
        prof: Profile::default(),
    };
    let rendered = frames.render_all(&mut engine, &mut off, &source, &mut sink, &bar);
    bar.finish_and_clear();
    rendered?;
    let stats = sink.finish()?;
    let wall = loop_start.elapsed();

    let adapter = &ctx.summary;
    let secs = wall.as_secs_f64();
    println!(
        "rendered    {} frames of {}×{} ({}× MSAA) to {}",
        plan.frames,
        plan.width,
        plan.height,
        off.renderer.samples(),
        plan.dir.display()
    );
    if let Some(g) = &args.gif {
        println!("gif         {}", g.display());
    }
    println!("fragments   {}", built.simulation.fragments.len());
    println!("engine      {}", engine.name());
    println!(
        "adapter     {} ({}, {})",
        adapter.name, adapter.backend, adapter.device_type
    );
    println!(
        "wall time   {secs:.2} s ({:.1} frames/s; setup {:.2} s before)",
        plan.frames as f64 / secs.max(1e-9),
        setup.as_secs_f64()
    );
    if args.profile {
        print_profile(&frames.prof, &stats, plan.frames, wall);
    }
    Ok(())
}

/// The frame loop and what it needs.
struct Frames<'a> {
    ctx: &'a GpuContext,
    loaded: &'a LoadedScene,
    plan: &'a Plan,
    given: Vec<Bomb>,
    has_ball: bool,
    profile: bool,
    prof: Profile,
}

impl Frames<'_> {
    /// The step of frame `k` (frame k is at time k / fps).
    fn step_of(&self, k: u64) -> u64 {
        self.loaded.scene.steps_until(k as f32 / self.plan.fps)
    }

    /// Advances `engine` to frame `k`'s step (waiting for the GPU under `--profile`, so
    /// that GPU compute counts as simulation rather than as readback).
    fn simulate(&self, engine: &mut Engine, k: u64) -> anyhow::Result<Duration> {
        let t = Instant::now();
        engine.advance_to_step(self.step_of(k))?;
        if self.profile {
            engine.finish()?;
        }
        Ok(t.elapsed())
    }

    /// Renders every frame. Frame `k + 1` is simulated right after frame `k` is
    /// submitted, so the simulation runs while the GPU (or lavapipe's threads) draws,
    /// and frame `k` is read back only when its readback slot is needed again, by then
    /// long finished; PNG encoding runs on the sink's threads meanwhile.
    fn render_all(
        &mut self,
        engine: &mut Engine,
        off: &mut Offscreen,
        source: &Source,
        sink: &mut FrameSink,
        bar: &ProgressBar,
    ) -> anyhow::Result<()> {
        let (device, queue) = (&self.ctx.device, &self.ctx.queue);
        let mut in_flight = std::collections::VecDeque::new();
        self.prof.simulate += self.simulate(engine, 0)?;
        for k in 0..self.plan.frames {
            let spheres = self.spheres(engine, off)?;
            if !off.can_submit()
                && let Some((j, pending)) = in_flight.pop_front()
            {
                self.write(off, sink, j, pending)?;
                bar.inc(1);
            }
            let t = Instant::now();
            let chunks = match source {
                Source::Gpu(b) => b.as_slice(),
                Source::Cpu(c) => {
                    c.upload_state(queue, &engine.cpu().fragments);
                    c.bindings()
                }
            };
            let pending = off.submit(device, queue, chunks, &spheres)?;
            self.prof.render += t.elapsed();
            if k + 1 < self.plan.frames {
                self.prof.simulate += self.simulate(engine, k + 1)?;
            }
            in_flight.push_back((k, pending));
        }
        while let Some((j, pending)) = in_flight.pop_front() {
            self.write(off, sink, j, pending)?;
            bar.inc(1);
        }
        Ok(())
    }

    /// Markers and ball at the engine's time (spawned bombs are read back from the
    /// GPU only when the scene has a ball).
    fn spheres(&self, engine: &Engine, off: &Offscreen) -> anyhow::Result<Vec<Sphere>> {
        let sim: &Simulation = engine.cpu();
        let downloaded;
        let spawned: &[Bomb] = match engine.gpu() {
            Some((_, g)) if self.has_ball && off.view.style.show_spawned => {
                downloaded = g.download_bombs()?;
                downloaded.get(self.given.len()..).unwrap_or_default()
            }
            Some(_) => &[],
            None => sim.spawned_bombs(),
        };
        Ok(frame_spheres(
            &off.view.style,
            off.view.scale(),
            engine.steps() as f32 * sim.step_size(),
            &self.given,
            |i| self.loaded.scene.bomb_color(i),
            spawned,
            sim.ball(),
        ))
    }

    /// Reads frame `j` back and queues it for encoding.
    fn write(
        &mut self,
        off: &mut Offscreen,
        sink: &mut FrameSink,
        j: u64,
        pending: Pending,
    ) -> anyhow::Result<()> {
        let t = Instant::now();
        let image = off.finish(&self.ctx.device, pending)?;
        self.prof.readback += t.elapsed();
        sink.push(j, self.plan.dir.join(frame_file_name(j)), image)?;
        Ok(())
    }
}

/// Bindings of the GPU simulation's own chunk buffers: drawn with no copy.
fn gpu_bindings(ctx: &GpuContext, off: &Offscreen, g: &GpuSimulation) -> Vec<ChunkBinding> {
    g.chunks()
        .iter()
        .map(|c| ChunkBinding::new(&ctx.device, &off.renderer, &c.rest, &c.state, c.fragments))
        .collect()
}

fn progress_bar(frames: u64) -> ProgressBar {
    let bar = ProgressBar::new(frames);
    if let Ok(style) = ProgressStyle::with_template(
        "{bar:40.cyan/blue} {pos}/{len} frames  {per_sec}  ETA {eta}  {elapsed_precise}",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

fn print_profile(p: &Profile, s: &SinkStats, frames: u64, wall: Duration) {
    let per = |d: Duration| d.as_secs_f64() * 1000.0 / frames.max(1) as f64;
    let share = |d: Duration| 100.0 * d.as_secs_f64() / wall.as_secs_f64().max(1e-9);
    println!("profile     (ms per frame, share of wall time)");
    println!(
        "  simulate  {:7.2} ms  {:5.1} %  (while the previous frame renders; GPU engine waited for)",
        per(p.simulate),
        share(p.simulate)
    );
    println!(
        "  render    {:7.2} ms  {:5.1} %  (upload, encode, submit: the driver may wait for the previous frame)",
        per(p.render),
        share(p.render)
    );
    println!(
        "  readback  {:7.2} ms  {:5.1} %  (waiting for the GPU, unpadding)",
        per(p.readback),
        share(p.readback)
    );
    println!(
        "  queue     {:7.2} ms  {:5.1} %  (waiting for a free encoder)",
        per(s.blocked),
        share(s.blocked)
    );
    println!(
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
