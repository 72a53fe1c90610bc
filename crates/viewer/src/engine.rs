//! The engine that simulates the scene: the CPU reference with keyframes
//! ([`Timeline`]) or `exploder-gpu` on the viewer's own wgpu device, behind one
//! interface.
//!
//! The GPU engine keeps its state on the device (the renderer draws straight from its
//! buffers); its keyframes are read back when a keyframe slot is passed and uploaded
//! again to seek. On a software adapter (lavapipe) the CPU engine is the quicker one.

use std::time::{Duration, Instant};

use exploder_gpu::{GpuContext, GpuSimulation};
use exploder_sim::{Ball, Bomb, Fragments, Scene, Simulation};

use crate::keyframes::{Keyframe, Keyframes, change_time};
use crate::timeline::Timeline;

/// Which engine simulates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EngineKind {
    /// The CPU reference (`exploder-sim`), with keyframes.
    #[default]
    Cpu,
    /// The compute kernels of `exploder-gpu`, on the viewer's device.
    Gpu,
}

impl EngineKind {
    /// Its name in the UI.
    pub fn label(self) -> &'static str {
        match self {
            EngineKind::Cpu => "CPU",
            EngineKind::Gpu => "GPU",
        }
    }
}

/// The bombs and ball of `scene` as the simulation takes them.
pub fn dynamics_of(scene: &Scene) -> (Vec<Bomb>, Option<Ball>) {
    scene.dynamics()
}

/// The GPU engine's state.
#[derive(Debug)]
pub struct GpuEngine {
    ctx: GpuContext,
    sim: GpuSimulation,
    /// The simulation at time 0 with the current bombs (CPU side).
    start: Simulation,
    /// A CPU simulation to restore keyframes into before uploading them.
    scratch: Simulation,
    keyframes: Keyframes,
    substeps: u64,
    frames: u64,
    frame: u64,
    spawned: Vec<Bomb>,
    spawned_frame: Option<u64>,
    step_time: Option<Duration>,
    generation: u64,
}

impl GpuEngine {
    /// Uploads `start` (any simulation; it is reset to time 0) to the device of `ctx`.
    pub fn new(
        ctx: GpuContext,
        mut start: Simulation,
        substeps: u32,
        frames: u64,
        budget: usize,
    ) -> Result<GpuEngine, String> {
        start.reset();
        let sim = GpuSimulation::new(&ctx, &start).map_err(|e| e.to_string())?;
        let frames = frames.max(1);
        Ok(GpuEngine {
            ctx,
            sim,
            keyframes: Keyframes::new(Keyframe::of(&start), frames, budget),
            scratch: start.clone(),
            start,
            substeps: u64::from(substeps.max(1)),
            frames,
            frame: 0,
            spawned: Vec::new(),
            spawned_frame: Some(0),
            step_time: None,
            generation: 0,
        })
    }

    /// The simulation on the device (its chunks are what the renderer draws).
    pub fn gpu(&self) -> &GpuSimulation {
        &self.sim
    }

    /// Bumped whenever the device buffers are replaced (bind groups must be redone).
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// The keyframes.
    pub fn keyframes(&self) -> &Keyframes {
        &self.keyframes
    }

    fn restore_at_or_before(&mut self, frame: u64) -> Result<(), String> {
        if let Some((f, kf)) = self.keyframes.at_or_before(frame) {
            kf.restore_into(&mut self.scratch);
            self.sim.upload(&self.scratch).map_err(|e| e.to_string())?;
            self.frame = f;
        }
        Ok(())
    }

    fn set_dynamics(&mut self, bombs: Vec<Bomb>, ball: Option<Ball>) -> Result<(), String> {
        let t = change_time(
            (self.start.given_bombs(), self.start.ball()),
            (&bombs, ball.as_ref()),
        );
        if t == f32::INFINITY {
            return Ok(());
        }
        let h = self.start.step_size();
        let fragments = std::mem::take(&mut self.start.fragments);
        self.start = Simulation::new(fragments, bombs.clone(), ball, h);
        let fragments = std::mem::take(&mut self.scratch.fragments);
        self.scratch = Simulation::new(fragments, bombs, ball, h);
        // The bomb buffer's size depends on the bombs: new device buffers, at time 0.
        self.sim = GpuSimulation::new(&self.ctx, &self.start).map_err(|e| e.to_string())?;
        self.generation += 1;
        let was = std::mem::replace(&mut self.frame, 0);
        self.spawned_frame = None;
        self.keyframes
            .invalidate_from(t, self.substeps as f64 * f64::from(h), h);
        self.restore_at_or_before(was)
    }

    fn advance_toward(&mut self, target: u64, deadline: Instant) -> Result<bool, String> {
        let target = target.min(self.frames - 1);
        if let Some((kf, _)) = self.keyframes.at_or_before(target)
            && (self.frame > target || kf > self.frame)
        {
            self.restore_at_or_before(target)?;
        }
        // Whole frames per submission, doubling while the deadline allows, cut at
        // keyframe slots.
        let mut batch = 1u64;
        while self.frame < target {
            let n = batch
                .min(target - self.frame)
                .min(self.keyframes.next_slot(self.frame) - self.frame);
            let t0 = Instant::now();
            self.sim
                .run_steps(n * self.substeps)
                .map_err(|e| e.to_string())?;
            self.sim.wait_idle().map_err(|e| e.to_string())?;
            let dt = t0.elapsed() / (n * self.substeps) as u32;
            self.step_time = Some(self.step_time.map_or(dt, |p| (p * 7 + dt) / 8));
            self.frame += n;
            if self.keyframes.wants(self.frame) {
                let kf = self.download()?;
                self.keyframes.insert(self.frame, kf);
            }
            let now = Instant::now();
            if now >= deadline {
                break;
            }
            if now + t0.elapsed() * 2 < deadline {
                batch *= 2;
            }
        }
        Ok(self.frame == target)
    }

    /// The device's progress as a keyframe (waits for the GPU).
    fn download(&self) -> Result<Keyframe, String> {
        let e = |e: exploder_gpu::GpuError| e.to_string();
        let (state, spawned) = self.sim.download().map_err(e)?;
        Ok(Keyframe {
            state,
            hit: self.sim.download_hit().map_err(e)?,
            spawned,
            steps: self.sim.steps(),
        })
    }

    fn spawned(&mut self) -> Result<&[Bomb], String> {
        if self.spawned_frame != Some(self.frame) {
            self.spawned = if self.start.ball().is_some() {
                let mut all = self.sim.download_bombs().map_err(|e| e.to_string())?;
                all.drain(..self.start.given_bombs().len().min(all.len()));
                all
            } else {
                Vec::new()
            };
            self.spawned_frame = Some(self.frame);
        }
        Ok(&self.spawned)
    }
}

/// The engine in use.
#[derive(Debug)]
pub enum Engine {
    /// The CPU reference with keyframes.
    Cpu(Box<Timeline>),
    /// The GPU kernels.
    Gpu(Box<GpuEngine>),
}

impl Engine {
    /// Which engine this is.
    pub fn kind(&self) -> EngineKind {
        match self {
            Engine::Cpu(_) => EngineKind::Cpu,
            Engine::Gpu(_) => EngineKind::Gpu,
        }
    }

    /// The simulation at time 0 (its fragments are at rest).
    pub fn start(&self) -> &Simulation {
        match self {
            Engine::Cpu(t) => t.start(),
            Engine::Gpu(g) => &g.start,
        }
    }

    /// Frame the engine's state is at.
    pub fn frame(&self) -> u64 {
        match self {
            Engine::Cpu(t) => t.frame(),
            Engine::Gpu(g) => g.frame,
        }
    }

    /// Number of fragments.
    pub fn fragment_count(&self) -> usize {
        self.start().fragments.len()
    }

    /// Mean wall time of one RK4 step, once some were taken.
    pub fn step_time(&self) -> Option<Duration> {
        match self {
            Engine::Cpu(t) => t.step_time(),
            Engine::Gpu(g) => g.step_time,
        }
    }

    /// Changes the number of frames of the animation.
    pub fn set_frame_count(&mut self, frames: u64) -> Result<(), String> {
        match self {
            Engine::Cpu(t) => t.set_frame_count(frames),
            Engine::Gpu(g) => {
                g.frames = frames.max(1);
                g.keyframes.set_frame_count(g.frames);
                if g.frame >= g.frames {
                    g.restore_at_or_before(g.frames - 1)?;
                }
            }
        }
        Ok(())
    }

    /// New bombs and ball: the state goes back to the latest keyframe from before the
    /// change could matter.
    pub fn set_dynamics(&mut self, bombs: Vec<Bomb>, ball: Option<Ball>) -> Result<(), String> {
        match self {
            Engine::Cpu(t) => {
                t.set_dynamics(bombs, ball);
                Ok(())
            }
            Engine::Gpu(g) => g.set_dynamics(bombs, ball),
        }
    }

    /// The keyframes.
    pub fn keyframes(&self) -> &Keyframes {
        match self {
            Engine::Cpu(t) => t.keyframes(),
            Engine::Gpu(g) => g.keyframes(),
        }
    }

    /// Simulates toward frame `target` until `deadline` (see
    /// [`Timeline::advance_toward`]); true once there.
    pub fn advance_toward(&mut self, target: u64, deadline: Instant) -> Result<bool, String> {
        match self {
            Engine::Cpu(t) => Ok(t.advance_toward(target, deadline)),
            Engine::Gpu(g) => g.advance_toward(target, deadline),
        }
    }

    /// The bombs the ball has spawned up to the current frame.
    pub fn spawned_bombs(&mut self) -> Result<Vec<Bomb>, String> {
        match self {
            Engine::Cpu(t) => Ok(t.simulation().spawned_bombs().to_vec()),
            Engine::Gpu(g) => g.spawned().map(<[Bomb]>::to_vec),
        }
    }

    /// The fragments as they are at the current frame (a readback for the GPU engine).
    pub fn current_fragments(&self) -> Result<std::borrow::Cow<'_, Fragments>, String> {
        match self {
            Engine::Cpu(t) => Ok(std::borrow::Cow::Borrowed(&t.simulation().fragments)),
            Engine::Gpu(g) => {
                let mut f = g.start.fragments.clone();
                g.sim.read_fragments(&mut f).map_err(|e| e.to_string())?;
                Ok(std::borrow::Cow::Owned(f))
            }
        }
    }
}
