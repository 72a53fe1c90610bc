//! The frame loop of `exploder render` and of the viewer's export: an [`Engine`]
//! advanced frame by frame, each frame drawn offscreen, read back and written as PNG
//! (and into a GIF), with progress reported through [`FrameProgress`].
//!
//! The loop keeps the GPU busy while the CPU encodes: frame `k + 1` is simulated and
//! submitted before frame `k` is read back, read-back images go through a bounded
//! queue to PNG encoder threads ([`FrameSink`]), and every file is written under a
//! temporary name and renamed when complete. The file rules are in [`files`]; the
//! signals that stop a run cleanly in [`interrupt`].

pub mod files;
pub mod interrupt;
mod sub_frames;

use std::collections::VecDeque;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use exploder_engine::Engine;
use exploder_gpu::GpuContext;
use exploder_sim::{Bomb, Scene};

use crate::motion_blur::{Accumulator, MotionBlur, SubFrameDraw};
use crate::readback::Pending;
use crate::sink::{FrameSink, GifOptions, SinkStats};
use crate::{
    ChunkBinding, CpuFragments, Offscreen, Sphere, View, frame_colliders, frame_spheres,
    gpu_bindings, supported_sample_count,
};

pub use files::{
    DEFAULT_MAX_FRAMES, Existing, FrameLoopError, check_frame_count, check_outputs, frame_file_name,
};
pub use interrupt::Interrupt;

/// Frames in flight on the GPU (readback buffers).
const READBACK_SLOTS: usize = 3;

/// What to render.
#[derive(Clone, Debug)]
pub struct FrameJob {
    /// Folder of the frames (created if missing).
    pub dir: PathBuf,
    /// Frames of the run: `first..frames` are rendered; frame `k` is at time `k / fps`.
    pub frames: u64,
    /// The first frame rendered (0 for a whole run). The frames before it are simulated
    /// exactly as in a whole run, not drawn, so a chunk is byte for byte the frames of
    /// one whole run. A GIF needs the whole run (`first = 0`).
    pub first: u64,
    /// Frames per second of the output (the simulation keeps the scene's step).
    pub fps: f32,
    /// The scene: its step count at a time, its bomb colours.
    pub scene: Scene,
    /// Image size in pixels.
    pub size: (u32, u32),
    /// Samples per pixel wanted (1 or 4); fewer when the adapter cannot.
    pub samples: u32,
    /// Camera, style and bounds.
    pub view: View,
    /// Also write a GIF.
    pub gif: Option<GifOptions>,
    /// What to do with outputs that exist: refuse before rendering, replace, or keep
    /// the good frames and render the rest.
    pub existing: Existing,
    /// The most frames this run may have ([`DEFAULT_MAX_FRAMES`] unless the user
    /// raised it); more is refused before anything starts.
    pub max_frames: u64,
    /// Wait for the GPU engine after each frame's steps, so that its compute time
    /// counts as simulation in [`Profile`] rather than as readback.
    pub profile: bool,
    /// Sub-frames per frame and the shutter ([`MotionBlur::of_scene`] unless overridden);
    /// off, every frame is drawn once at its own step as without the key.
    pub motion_blur: MotionBlur,
}

/// Told about the loop's progress; may stop it.
pub trait FrameProgress {
    /// `done` of `total` frames have been handed to the encoders.
    fn frame_done(&mut self, done: u64, total: u64);

    /// True to stop before the next frame: the frames queued for writing are written
    /// whole, those still on the GPU are dropped and so is the GIF; no temporary file
    /// stays.
    fn cancelled(&self) -> bool {
        false
    }
}

/// No progress reporting.
impl FrameProgress for () {
    fn frame_done(&mut self, _: u64, _: u64) {}
}

/// Accumulated time per phase of the loop.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Profile {
    /// Advancing the engine (while the previous frame renders).
    pub simulate: Duration,
    /// Upload, encode, submit.
    pub render: Duration,
    /// Waiting for the GPU and unpadding.
    pub readback: Duration,
}

/// What a finished loop did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rendered {
    /// Frames written.
    pub frames: u64,
    /// Frames a resumed run found complete and kept.
    pub kept: u64,
    /// Stopped by [`FrameProgress::cancelled`].
    pub cancelled: bool,
    /// Samples per pixel used.
    pub samples: u32,
    /// Images drawn: one per frame rendered, or with motion blur each frame's distinct
    /// sub-frames.
    pub drawn: u64,
    /// Time of the loop itself, from the first frame's steps to the last file.
    pub wall: Duration,
    /// Time per phase.
    pub profile: Profile,
    /// Time of the encoder threads.
    pub sink: SinkStats,
}

/// The fragments the renderer draws from: the GPU simulation's buffers, or uploads of
/// the CPU state.
enum Source {
    Gpu(Vec<ChunkBinding>),
    Cpu(CpuFragments),
}

/// Renders every frame of `job`, simulated by `engine` from its current state, on
/// `ctx` (which must be the GPU engine's own context). Refuses too many frames and
/// existing outputs first (see [`check_frame_count`], [`check_outputs`]).
pub fn render_frames(
    ctx: &GpuContext,
    engine: &mut Engine,
    job: &FrameJob,
    progress: &mut dyn FrameProgress,
) -> Result<Rendered, FrameLoopError> {
    check_frame_count(job.frames, job.max_frames)?;
    check_outputs(
        &job.dir,
        job.first..job.frames,
        job.gif.as_ref().map(|g| g.path.as_path()),
        job.existing,
    )?;
    files::create_dir(&job.dir)?;
    if job.existing == Existing::Resume {
        files::remove_stale_temporaries(&job.dir);
    }
    let samples = job.samples.min(supported_sample_count(&ctx.adapter));
    let (width, height) = job.size;
    let mut off = Offscreen::with_samples(
        &ctx.device,
        samples,
        width,
        height,
        job.view.clone(),
        READBACK_SLOTS,
    )?;
    let mut source = match engine.gpu() {
        Some((_, g)) => Source::Gpu(gpu_bindings(&ctx.device, &off.renderer, g)),
        None => Source::Cpu(CpuFragments::new(
            &ctx.device,
            &off.renderer,
            &engine.cpu().fragments,
        )),
    };
    if let Some(look) = &job.view.look {
        let (device, queue, look) = (&ctx.device, &ctx.queue, &look.0);
        match &mut source {
            Source::Gpu(b) => off.renderer.attach_look(device, queue, b, look),
            Source::Cpu(c) => c.attach_look(device, queue, &off.renderer, look),
        }
    }
    let blur = job
        .motion_blur
        .is_on()
        .then(|| Accumulator::new(&ctx.device, &off.target))
        .transpose()?;
    let threads = std::thread::available_parallelism()
        .map_or(2, |n| n.get())
        .clamp(1, 8);
    let mut sink = FrameSink::new(threads, threads * 2, job.gif.clone())?;
    let start = Instant::now();
    let mut frames = Frames {
        ctx,
        job,
        given: engine.cpu().given_bombs().to_vec(),
        prof: Profile::default(),
        done: 0,
        kept: 0,
        drawn: 0,
        blur,
        progress,
    };
    // On an error the sink is dropped, which stops it like a cancel.
    let cancelled = frames.render_all(engine, &mut off, &source, &mut sink)?;
    let (kept, profile, drawn) = (frames.kept, frames.prof, frames.drawn);
    let (written, sink) = if cancelled {
        (sink.cancel(), SinkStats::default())
    } else {
        let stats = sink.finish()?;
        (stats.written, stats)
    };
    Ok(Rendered {
        frames: written,
        kept,
        cancelled,
        samples: off.renderer.samples(),
        drawn,
        wall: start.elapsed(),
        profile,
        sink,
    })
}

/// The loop's state.
struct Frames<'a> {
    ctx: &'a GpuContext,
    job: &'a FrameJob,
    given: Vec<Bomb>,
    prof: Profile,
    /// Frames handed to the sink or kept.
    done: u64,
    /// Frames kept by a resumed run.
    kept: u64,
    /// Images drawn (frames or sub-frames).
    drawn: u64,
    /// The sum of sub-frames, with motion blur on.
    blur: Option<Accumulator>,
    progress: &'a mut dyn FrameProgress,
}

/// A frame rendered and waiting for its readback.
type InFlight = VecDeque<(u64, Pending)>;

impl Frames<'_> {
    /// The step of frame `k` (frame k is at time k / fps).
    fn step_of(&self, k: u64) -> u64 {
        self.job.scene.steps_until(k as f32 / self.job.fps)
    }

    /// Advances `engine` to frame `k`'s first step: its own, or with motion blur the
    /// step of its first sub-frame.
    fn simulate(&mut self, engine: &mut Engine, k: u64) -> Result<(), FrameLoopError> {
        let step = match self.blur {
            Some(_) => self.first_sub_frame_step(k),
            None => self.step_of(k),
        };
        self.simulate_to(engine, step)
    }

    /// Advances `engine` to `step` (waiting for the GPU when profiling).
    fn simulate_to(&mut self, engine: &mut Engine, step: u64) -> Result<(), FrameLoopError> {
        let t = Instant::now();
        engine.advance_to_step(step)?;
        if self.job.profile {
            engine.finish()?;
        }
        self.prof.simulate += t.elapsed();
        Ok(())
    }

    /// Renders every frame; true when cancelled (the frames in flight are then
    /// dropped unread). Frame `k + 1` is simulated right after frame `k` is submitted,
    /// so the simulation runs while the GPU (or a software rasteriser's threads) draws,
    /// and frame `k` is read back only when its readback slot is needed again; PNG
    /// encoding runs on the sink's threads. A frame a resumed run keeps is still
    /// simulated through (the state of later frames depends on it), not drawn.
    fn render_all(
        &mut self,
        engine: &mut Engine,
        off: &mut Offscreen,
        source: &Source,
        sink: &mut FrameSink,
    ) -> Result<bool, FrameLoopError> {
        let mut in_flight = InFlight::new();
        let total = self.job.frames - self.job.first.min(self.job.frames);
        self.simulate(engine, 0)?;
        for k in 0..self.job.frames {
            if self.progress.cancelled() {
                return Ok(true);
            }
            if k < self.job.first {
                // Before the chunk: simulated through, frame by frame (and sub-frame by
                // sub-frame) as a whole run.
                self.pass_sub_frames(engine, k)?;
                self.simulate(engine, k + 1)?;
                continue;
            }
            match self.kept_frame(k) {
                Some(image) => {
                    if sink.wants_for_gif(k) {
                        // The GIF takes the frames in order: the earlier ones go first.
                        self.flush(off, sink, &mut in_flight)?;
                        sink.keep(k, image)?;
                    }
                    self.kept += 1;
                    self.done += 1;
                    self.progress.frame_done(self.done, total);
                    self.pass_sub_frames(engine, k)?;
                }
                None => {
                    let pending =
                        self.submit_frame(engine, off, source, sink, &mut in_flight, k)?;
                    in_flight.push_back((k, pending));
                }
            }
            if k + 1 < self.job.frames {
                self.simulate(engine, k + 1)?;
            }
        }
        self.flush(off, sink, &mut in_flight)?;
        Ok(false)
    }

    /// The existing frame `k` when resuming and it is complete.
    fn kept_frame(&self, k: u64) -> Option<crate::Image> {
        if self.job.existing != Existing::Resume {
            return None;
        }
        files::kept_frame(&self.job.dir.join(frame_file_name(k)), self.job.size)
    }

    /// Draws the engine's current state (reading back the oldest frame in flight first
    /// when every readback slot is busy): a whole frame, or with `sub` one sub-frame
    /// into the blur's sum, of which only the last is read back (its ticket is returned).
    fn submit(
        &mut self,
        engine: &Engine,
        off: &mut Offscreen,
        source: &Source,
        sink: &mut FrameSink,
        in_flight: &mut InFlight,
        sub: Option<SubFrameDraw<'_>>,
    ) -> Result<Option<Pending>, FrameLoopError> {
        let (device, queue) = (&self.ctx.device, &self.ctx.queue);
        let spheres = self.spheres(engine, off)?;
        let t = engine.steps() as f32 * engine.cpu().step_size();
        let colliders = engine.cpu().colliders().iter().map(|c| &c.collider);
        let colliders = frame_colliders(t, colliders, |i| self.job.scene.collider_color(i));
        off.renderer.set_colliders(device, queue, &colliders);
        let reads = sub.is_none_or(|s| s.last);
        if reads
            && !off.can_submit()
            && let Some((j, pending)) = in_flight.pop_front()
        {
            self.write(off, sink, j, pending)?;
        }
        let t = Instant::now();
        let chunks = match source {
            Source::Gpu(b) => b.as_slice(),
            Source::Cpu(c) => {
                c.upload_state(queue, &engine.cpu().fragments);
                c.bindings()
            }
        };
        let pending = match sub {
            Some(sub) => off.submit_sub_frame(device, queue, chunks, &spheres, sub)?,
            None => Some(off.submit(device, queue, chunks, &spheres)?),
        };
        self.prof.render += t.elapsed();
        self.drawn += 1;
        Ok(pending)
    }

    /// Reads back and queues every frame in flight, oldest first.
    fn flush(
        &mut self,
        off: &mut Offscreen,
        sink: &mut FrameSink,
        in_flight: &mut InFlight,
    ) -> Result<(), FrameLoopError> {
        while let Some((j, pending)) = in_flight.pop_front() {
            self.write(off, sink, j, pending)?;
        }
        Ok(())
    }

    /// Markers and ball at the engine's time (spawned bombs only when they are shown:
    /// with the GPU engine they are read back, [`Engine::spawned_bombs`]).
    fn spheres(&self, engine: &Engine, off: &Offscreen) -> Result<Vec<Sphere>, FrameLoopError> {
        let sim = engine.cpu();
        let spawned = if off.view.style.show_spawned {
            engine.spawned_bombs()?
        } else {
            Vec::new()
        };
        Ok(frame_spheres(
            &off.view.style,
            off.view.scale(),
            engine.steps() as f32 * sim.step_size(),
            &self.given,
            |i| self.job.scene.bomb_color(i),
            &spawned,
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
    ) -> Result<(), FrameLoopError> {
        let t = Instant::now();
        let image = off.finish(&self.ctx.device, pending)?;
        self.prof.readback += t.elapsed();
        sink.push(j, self.job.dir.join(frame_file_name(j)), image)?;
        self.done += 1;
        let total = self.job.frames - self.job.first.min(self.job.frames);
        self.progress.frame_done(self.done, total);
        Ok(())
    }
}
