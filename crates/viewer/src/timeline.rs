//! The viewer's timeline: an [`Engine`] (the CPU reference or the GPU kernels, chosen
//! like everywhere else by `exploder-engine`) advanced frame by frame, with
//! [`Keyframes`] so that scrubbing and re-simulation need few steps.
//!
//! Work is bounded by a deadline: [`Timeline::advance_toward`] stops after the first
//! batch of frames that passes it, so the UI stays responsive while a long
//! re-simulation catches up over several UI frames. The GPU engine keeps its state on
//! the device (the renderer draws straight from its buffers), and its keyframes too
//! ([`Held::Device`]): nothing in stepping or seeking waits for a readback.
//!
//! Where the host cannot wait for the device (the web, `platform::CAN_BLOCK`), a paced
//! advance submits one batch of frames and submits the next only once the device has
//! finished it, so queued work never runs far ahead of the UI.

use std::borrow::Cow;
use std::future::Future;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use crate::platform::Instant;

use exploder_engine::{Engine, EngineKind};
use exploder_sim::{Ball, Bomb, Collider, Fragments, Physics, Simulation};

use crate::keyframes::{Held, Keyframe, Keyframes, change_time};

/// The most frames one GPU batch submits: doubling stops there (a long seek passes
/// dozens of keyframe slots, and the count must not overflow).
const MAX_BATCH: u64 = 1 << 10;

/// Frames of a paced batch: how many are on the device unfinished, and the size and
/// device time of the last batch finished.
#[derive(Debug, Default)]
struct Pacing {
    in_flight: Arc<AtomicU64>,
    last: Arc<Mutex<Option<(u64, Duration)>>>,
    batch: u64,
}

/// The simulation of a scene over the frames of its animation.
#[derive(Debug)]
pub struct Timeline {
    /// The simulation at time 0 with the current bombs and ball.
    start: Simulation,
    /// The working engine, at frame `frame`.
    engine: Engine,
    frame: u64,
    substeps: u64,
    frames: u64,
    keyframes: Keyframes,
    step_time: Option<Duration>,
    pacing: Pacing,
}

/// Errors of the engine as the viewer shows them.
fn text(e: exploder_gpu::GpuError) -> String {
    e.to_string()
}

impl Timeline {
    /// A timeline on the CPU engine of `frames` frames (frame 0 is time 0) of
    /// `substeps` steps each, starting from `start` (any simulation; it is reset to
    /// time 0), keeping keyframes within `budget` bytes.
    pub fn new(start: Simulation, substeps: u32, frames: u64, budget: usize) -> Timeline {
        let mut start = start;
        start.reset();
        let engine = Engine::cpu_engine(start.clone());
        Self::with_engine(engine, start, substeps, frames, budget)
    }

    /// [`Timeline::new`] on the GPU engine of `ctx` (`None`: the CPU engine).
    pub fn on(
        ctx: Option<std::sync::Arc<exploder_gpu::GpuContext>>,
        mut start: Simulation,
        substeps: u32,
        frames: u64,
        budget: usize,
    ) -> Result<Timeline, String> {
        start.reset();
        let engine = Engine::with_context(ctx, &start).map_err(text)?;
        Ok(Self::with_engine(engine, start, substeps, frames, budget))
    }

    fn with_engine(
        engine: Engine,
        start: Simulation,
        substeps: u32,
        frames: u64,
        budget: usize,
    ) -> Timeline {
        let frames = frames.max(1);
        Timeline {
            keyframes: Keyframes::new(Keyframe::of(&start), frames, budget),
            start,
            engine,
            frame: 0,
            substeps: u64::from(substeps.max(1)),
            frames,
            step_time: None,
            pacing: Pacing::default(),
        }
    }

    /// Which engine simulates ([`EngineKind::Cpu`] or [`EngineKind::Gpu`]).
    pub fn kind(&self) -> EngineKind {
        self.engine.kind()
    }

    /// The engine (its GPU chunks are what the renderer draws).
    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// The keyframes.
    pub fn keyframes(&self) -> &Keyframes {
        &self.keyframes
    }

    /// The frame the working simulation is at.
    pub fn frame(&self) -> u64 {
        self.frame
    }

    /// Frames in the animation.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// The working simulation (at [`Timeline::frame`] with the CPU engine; with the
    /// GPU engine as of its last readback or restore).
    pub fn simulation(&self) -> &Simulation {
        self.engine.cpu()
    }

    /// The simulation at time 0.
    pub fn start(&self) -> &Simulation {
        &self.start
    }

    /// Number of fragments.
    pub fn fragment_count(&self) -> usize {
        self.start.fragments.len()
    }

    /// Mean wall time of one RK4 step over recent frames.
    pub fn step_time(&self) -> Option<Duration> {
        self.step_time
    }

    fn seconds_per_frame(&self) -> f64 {
        self.substeps as f64 * f64::from(self.start.step_size())
    }

    /// Changes the animation's length.
    pub fn set_frame_count(&mut self, frames: u64) -> Result<(), String> {
        self.frames = frames.max(1);
        self.keyframes.set_frame_count(self.frames);
        if self.frame >= self.frames {
            self.restore_at_or_before(self.frames - 1)?;
        }
        Ok(())
    }

    /// New bombs and ball. Keyframes from before the first time the change can matter
    /// ([`change_time`]) are kept; the working simulation goes back to the latest of
    /// them at or before its frame. Returns the frame it went back to.
    pub fn set_dynamics(&mut self, bombs: Vec<Bomb>, ball: Option<Ball>) -> Result<u64, String> {
        let t = change_time(
            (self.start.given_bombs(), self.start.ball()),
            (&bombs, ball.as_ref()),
        );
        if t == f32::INFINITY {
            return Ok(self.frame);
        }
        let h = self.start.step_size();
        let physics = *self.start.physics();
        let colliders = self.start.collider_list();
        let fragments = std::mem::take(&mut self.start.fragments);
        self.start = Simulation::new(fragments, bombs.clone(), ball, h)
            .with_colliders(colliders)
            .with_physics(physics);
        let given = bombs.len();
        self.engine.set_dynamics(bombs, ball).map_err(text)?;
        let was = std::mem::replace(&mut self.frame, 0);
        let spf = self.seconds_per_frame();
        self.keyframes.invalidate_from(t, spf, h);
        self.keyframes.retain(|k| match k {
            Held::Device(s) => s.fits_given(given),
            Held::Host(_) => true,
        });
        self.restore_at_or_before(was)?;
        Ok(self.frame)
    }

    /// New docs/model.md §5 extensions. They act from time 0 and change what a keyframe holds
    /// (spin only with rotation), so every keyframe goes and the working simulation
    /// goes back to frame 0. Returns the frame it went back to.
    pub fn set_physics(&mut self, physics: Physics) -> Result<u64, String> {
        if *self.start.physics() == physics {
            return Ok(self.frame);
        }
        self.start.set_physics(physics);
        self.engine.set_physics(physics).map_err(text)?;
        let budget = self.keyframes.budget();
        self.keyframes = Keyframes::new(Keyframe::of(&self.start), self.frames, budget);
        self.frame = 0;
        Ok(0)
    }

    /// New colliders (docs/model.md §8). A keyframe holds each collider's hit flags, so
    /// none of them fits the new list: every keyframe goes and the working simulation
    /// goes back to frame 0 (as for [`Timeline::set_physics`]). Returns that frame.
    pub fn set_colliders(&mut self, colliders: Vec<Collider>) -> Result<u64, String> {
        self.start.set_colliders(colliders.clone());
        self.engine.set_colliders(colliders).map_err(text)?;
        let budget = self.keyframes.budget();
        self.keyframes = Keyframes::new(Keyframe::of(&self.start), self.frames, budget);
        self.frame = 0;
        Ok(0)
    }

    /// Puts the latest keyframe at or before `frame` into the working engine.
    fn restore_at_or_before(&mut self, frame: u64) -> Result<(), String> {
        if let Some((f, kf)) = self.keyframes.at_or_before(frame) {
            match kf {
                Held::Host(kf) => self.engine.restore(|sim| kf.restore_into(sim)),
                Held::Device(s) => self.engine.restore_snapshot(s),
            }
            .map_err(text)?;
            self.frame = f;
        }
        Ok(())
    }

    /// The engine's progress as a keyframe (a device copy with the GPU engine).
    fn keyframe(&mut self) -> Result<Held, String> {
        Ok(match self.engine.snapshot().map_err(text)? {
            Some(s) => Held::Device(s),
            None => Held::Host(Keyframe::of(self.engine.cpu())),
        })
    }

    /// Moves the working simulation toward frame `target` (clamped to the animation):
    /// restores the nearest keyframe at or before it when that saves work, then steps,
    /// storing keyframes on the way, until `target` is reached or `deadline` has
    /// passed (at least one frame is always simulated). The CPU engine steps frame by
    /// frame; the GPU engine submits whole frames in batches that double while the
    /// deadline allows, cut at keyframe slots. Where the host cannot wait for the
    /// device, one batch is submitted per call, and none while the last is unfinished.
    /// Returns true when at `target`.
    pub fn advance_toward(&mut self, target: u64, deadline: Instant) -> Result<bool, String> {
        let paced = self.engine.gpu().is_some() && !exploder_gpu::platform::CAN_BLOCK;
        self.advance(target, deadline, paced)
    }

    /// [`Timeline::advance_toward`] without pacing: where the host cannot wait, every
    /// frame is queued on the device now (the next readback or drawn frame waits).
    pub fn advance_unpaced(&mut self, target: u64, deadline: Instant) -> Result<bool, String> {
        self.advance(target, deadline, false)
    }

    fn advance(&mut self, target: u64, deadline: Instant, paced: bool) -> Result<bool, String> {
        let target = target.min(self.frames - 1);
        if paced && self.pacing.in_flight.load(Ordering::Acquire) > 0 {
            return Ok(false);
        }
        if let Some((kf, _)) = self.keyframes.at_or_before(target)
            && (self.frame > target || kf > self.frame)
        {
            self.restore_at_or_before(target)?;
        }
        let batches = self.engine.gpu().is_some();
        let mut batch = if paced { self.paced_batch(deadline) } else { 1 };
        while self.frame < target {
            let n = batch
                .min(target - self.frame)
                .min(self.keyframes.next_slot(self.frame) - self.frame);
            let t0 = Instant::now();
            self.engine.run_steps(n * self.substeps).map_err(text)?;
            if paced {
                self.on_done(n, t0);
            }
            self.engine.finish().map_err(text)?;
            if !paced {
                let dt = t0.elapsed() / (n * self.substeps) as u32;
                self.step_time = Some(self.step_time.map_or(dt, |p| (p * 7 + dt) / 8));
            }
            self.frame += n;
            if self.keyframes.wants(self.frame) {
                let kf = self.keyframe()?;
                self.keyframes.insert(self.frame, kf);
            }
            let now = Instant::now();
            if paced || now >= deadline {
                break;
            }
            if batches && now + t0.elapsed() * 2 < deadline {
                batch = (batch * 2).min(MAX_BATCH);
            }
        }
        Ok(self.frame == target)
    }

    /// The size of the next paced batch: twice the last when the device finished it
    /// in under half the time to `deadline`, half when it took longer than that time.
    fn paced_batch(&mut self, deadline: Instant) -> u64 {
        let room = deadline.saturating_duration_since(Instant::now());
        let last = self.pacing.last.lock().map_or(None, |mut l| l.take());
        if let Some((frames, took)) = last {
            let dt = took / (frames * self.substeps).max(1) as u32;
            self.step_time = Some(self.step_time.map_or(dt, |p| (p * 7 + dt) / 8));
            self.pacing.batch = if took * 2 < room {
                (frames * 2).min(MAX_BATCH)
            } else if took > room {
                (frames / 2).max(1)
            } else {
                frames
            };
        }
        self.pacing.batch.max(1)
    }

    /// Counts `frames` submitted at `t0` as unfinished until the device says they are
    /// done, and then keeps how long they took.
    fn on_done(&self, frames: u64, t0: Instant) {
        let (in_flight, last) = (self.pacing.in_flight.clone(), self.pacing.last.clone());
        in_flight.fetch_add(frames, Ordering::AcqRel);
        self.engine.on_work_done(move || {
            in_flight.fetch_sub(frames, Ordering::AcqRel);
            if let Ok(mut l) = last.lock() {
                *l = Some((frames, t0.elapsed()));
            }
        });
    }

    /// Whether frames submitted by a paced advance are still running on the device.
    pub fn busy(&self) -> bool {
        self.pacing.in_flight.load(Ordering::Acquire) > 0
    }

    /// Runs to `target` without a deadline (and without pacing: the device queues the
    /// work, and the next readback or frame waits for it).
    pub fn seek(&mut self, target: u64) -> Result<(), String> {
        let far = Instant::now() + Duration::from_secs(3600);
        while !self.advance_unpaced(target, far)? {}
        Ok(())
    }

    /// Calls `visit` with the engine at each of `steps` (ascending: the sub-frames of a
    /// blurred frame, `MotionBlur::sub_frames`) and its index, then returns the working
    /// simulation to its frame. Starts from the latest keyframe at or before the first
    /// step when the engine is past it; stores no keyframes (sub-frame steps are not
    /// frames). The states are those of a straight run: the engine only steps forward.
    pub fn visit_steps(
        &mut self,
        steps: &[u64],
        mut visit: impl FnMut(&Engine, usize) -> Result<(), String>,
    ) -> Result<(), String> {
        let here = self.frame;
        let Some(&first) = steps.first() else {
            return Ok(());
        };
        if self.engine.steps() > first {
            self.restore_at_or_before((first / self.substeps).min(here))?;
        }
        let visited = steps.iter().enumerate().try_for_each(|(i, &s)| {
            self.engine.advance_to_step(s).map_err(text)?;
            visit(&self.engine, i)
        });
        if self.frame != here || self.engine.steps() != here * self.substeps {
            self.restore_at_or_before(here)?;
            self.engine
                .run_steps((here - self.frame) * self.substeps)
                .map_err(text)?;
            self.engine.finish().map_err(text)?;
            self.frame = here;
        }
        visited
    }

    /// The bombs the ball and the colliders have spawned up to the current frame, as a
    /// future that owns what it reads (a device copy with the GPU engine; ready at once
    /// where the host may wait, else after the page's event loop has run).
    pub fn spawned_bombs_later(
        &self,
    ) -> Result<impl Future<Output = Result<Vec<Bomb>, String>> + 'static + use<>, String> {
        let fut = self.engine.spawned_bombs_later().map_err(text)?;
        Ok(async move { fut.await.map_err(text) })
    }

    /// The fragments as they are at the current frame, as a future that owns what it
    /// reads ([`Timeline::spawned_bombs_later`]).
    pub fn fragments_later(
        &self,
    ) -> Result<impl Future<Output = Result<Fragments, String>> + 'static + use<>, String> {
        let fut = self.engine.fragments_later().map_err(text)?;
        Ok(async move { fut.await.map_err(text) })
    }

    /// The fragments as they are at the current frame (a readback with the GPU
    /// engine, waited for: native targets only).
    pub fn current_fragments(&self) -> Result<Cow<'_, Fragments>, String> {
        self.engine.fragments().map_err(text)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;
    use exploder_sim::Fragments;
    use glam::Vec3;

    fn bomb(start: f32) -> Bomb {
        Bomb {
            origin: [0.0, -0.5, 0.0],
            start,
            duration: 0.3,
            a: 1.0,
            b: 0.0,
            c: 0.05,
            expansion: 4.0,
        }
    }

    fn small(bombs: Vec<Bomb>) -> Simulation {
        let tris: Vec<[Vec3; 3]> = (0..50)
            .map(|i| {
                let x = i as f32 * 0.1;
                [
                    Vec3::new(x, 0.0, 0.0),
                    Vec3::new(x + 0.05, 0.0, 0.0),
                    Vec3::new(x, 0.05, 0.0),
                ]
            })
            .collect();
        Simulation::new(Fragments::from_triangles(&tris), bombs, None, 1.0 / 120.0)
    }

    #[test]
    fn seeking_matches_a_straight_run() {
        let mut tl = Timeline::new(small(vec![bomb(0.05)]), 2, 40, 4000);
        assert!(
            tl.keyframes().interval() > 1,
            "a tiny budget spaces keyframes"
        );
        tl.seek(30).unwrap();
        tl.seek(7).unwrap();
        let mut straight = small(vec![bomb(0.05)]);
        straight.run_steps(14);
        assert_eq!(tl.simulation().fragments.state, straight.fragments.state);
        assert_eq!(tl.simulation().steps(), 14);
        tl.seek(39).unwrap();
        straight.run_steps(64);
        assert_eq!(tl.simulation().fragments.state, straight.fragments.state);
        assert!(
            tl.keyframes().memory()
                <= 4000 + 2 * tl.keyframes().at_or_before(0).map_or(0, |k| k.1.bytes())
        );
    }

    #[test]
    fn visited_steps_are_a_straight_runs_and_the_frame_comes_back() {
        let mut tl = Timeline::new(small(vec![bomb(0.05)]), 4, 40, 1 << 20);
        tl.seek(20).unwrap();
        let at_20 = tl.simulation().fragments.state.clone();
        // Around frame 20 (step 80), before and after it, as a centred shutter.
        let steps = [77, 79, 81, 83];
        let mut seen = Vec::new();
        tl.visit_steps(&steps, |e, i| {
            seen.push((i, e.steps(), e.cpu().fragments.state.clone()));
            Ok(())
        })
        .unwrap();
        for (i, step, state) in seen {
            assert_eq!(step, steps[i]);
            let mut straight = small(vec![bomb(0.05)]);
            straight.run_steps(step);
            assert_eq!(state, straight.fragments.state, "step {step}");
        }
        assert_eq!(tl.frame(), 20);
        assert_eq!(tl.simulation().steps(), 80);
        assert_eq!(
            tl.simulation().fragments.state,
            at_20,
            "back at frame 20 bitwise"
        );
        // A failing visit still brings the frame back, and says why.
        let e = tl.visit_steps(&[90], |_, _| Err("no".into()));
        assert_eq!(e, Err("no".to_string()));
        assert_eq!(tl.simulation().steps(), 80);
    }

    #[test]
    fn new_bombs_keep_the_keyframes_before_they_act() {
        let mut tl = Timeline::new(small(vec![bomb(0.05)]), 2, 60, 1 << 20);
        tl.seek(50).unwrap();
        // A second bomb at 0.25 s (frame 15 at 60 fps): keyframes up to ~frame 14 stay.
        let bombs = vec![bomb(0.05), bomb(0.25)];
        let back_to = tl.set_dynamics(bombs.clone(), None).unwrap();
        assert!((13..15).contains(&back_to), "went back to frame {back_to}");
        tl.seek(50).unwrap();
        let mut straight = small(bombs);
        straight.run_steps(100);
        assert_eq!(
            tl.simulation().fragments.state,
            straight.fragments.state,
            "bitwise a fresh run"
        );
        assert_eq!(tl.start().given_bombs().len(), 2);
        // Changing the first bomb invalidates everything after its start.
        let mut first = bomb(0.05);
        first.a = 3.0;
        assert!(tl.set_dynamics(vec![first, bomb(0.25)], None).unwrap() <= 3);
    }
}
