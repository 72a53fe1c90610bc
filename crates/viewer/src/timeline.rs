//! The CPU engine's timeline: the reference [`Simulation`] advanced frame by frame,
//! with [`Keyframes`] so that scrubbing and re-simulation need few steps.
//!
//! Work is bounded by a deadline: [`Timeline::advance_toward`] stops after the first
//! frame that passes it, so the UI stays responsive while a long re-simulation
//! catches up over several UI frames.

use std::time::{Duration, Instant};

use exploder_sim::{Ball, Bomb, Simulation};

use crate::keyframes::{Keyframe, Keyframes, change_time};

/// The simulation of a scene over the frames of its animation.
#[derive(Debug)]
pub struct Timeline {
    /// The simulation at time 0 with the current bombs and ball.
    start: Simulation,
    /// The working simulation, at frame `frame`.
    sim: Simulation,
    frame: u64,
    substeps: u64,
    frames: u64,
    keyframes: Keyframes,
    step_time: Option<Duration>,
}

impl Timeline {
    /// A timeline of `frames` frames (frame 0 is time 0) of `substeps` steps each,
    /// starting from `start` (any simulation; it is reset to time 0), keeping
    /// keyframes within `budget` bytes.
    pub fn new(mut start: Simulation, substeps: u32, frames: u64, budget: usize) -> Timeline {
        start.reset();
        let sim = start.clone();
        let frames = frames.max(1);
        Timeline {
            keyframes: Keyframes::new(Keyframe::of(&start), frames, budget),
            start,
            sim,
            frame: 0,
            substeps: u64::from(substeps.max(1)),
            frames,
            step_time: None,
        }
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

    /// The working simulation (at [`Timeline::frame`]).
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// The simulation at time 0.
    pub fn start(&self) -> &Simulation {
        &self.start
    }

    /// Mean wall time of one RK4 step over recent frames.
    pub fn step_time(&self) -> Option<Duration> {
        self.step_time
    }

    fn seconds_per_frame(&self) -> f64 {
        self.substeps as f64 * f64::from(self.start.step_size())
    }

    /// Changes the animation's length.
    pub fn set_frame_count(&mut self, frames: u64) {
        self.frames = frames.max(1);
        self.keyframes.set_frame_count(self.frames);
        if self.frame >= self.frames {
            self.restore_at_or_before(self.frames - 1);
        }
    }

    /// New bombs and ball. Keyframes from before the first time the change can matter
    /// ([`change_time`]) are kept; the working simulation goes back to the latest of
    /// them at or before its frame. Returns the frame it went back to.
    pub fn set_dynamics(&mut self, bombs: Vec<Bomb>, ball: Option<Ball>) -> u64 {
        let t = change_time(
            (self.start.given_bombs(), self.start.ball()),
            (&bombs, ball.as_ref()),
        );
        if t == f32::INFINITY {
            return self.frame;
        }
        let h = self.start.step_size();
        let fragments = std::mem::take(&mut self.start.fragments);
        self.start = Simulation::new(fragments, bombs.clone(), ball, h);
        let fragments = std::mem::take(&mut self.sim.fragments);
        self.sim = Simulation::new(fragments, bombs, ball, h);
        let spf = self.seconds_per_frame();
        self.keyframes.invalidate_from(t, spf, h);
        self.restore_at_or_before(self.frame);
        self.frame
    }

    /// Puts the latest keyframe at or before `frame` into the working simulation.
    fn restore_at_or_before(&mut self, frame: u64) {
        if let Some((f, kf)) = self.keyframes.at_or_before(frame) {
            kf.restore_into(&mut self.sim);
            self.frame = f;
        }
    }

    /// Moves the working simulation toward frame `target` (clamped to the animation):
    /// restores the nearest keyframe at or before it when that saves work, then steps
    /// frame by frame, storing keyframes on the way, until `target` is reached or
    /// `deadline` has passed (at least one frame is always simulated). Returns true
    /// when the simulation is at `target`.
    pub fn advance_toward(&mut self, target: u64, deadline: Instant) -> bool {
        let target = target.min(self.frames - 1);
        if let Some((kf, _)) = self.keyframes.at_or_before(target)
            && (self.frame > target || kf > self.frame)
        {
            self.restore_at_or_before(target);
        }
        while self.frame < target {
            let t0 = Instant::now();
            self.sim.run_steps(self.substeps);
            let dt = t0.elapsed() / self.substeps as u32;
            self.step_time = Some(self.step_time.map_or(dt, |p| (p * 7 + dt) / 8));
            self.frame += 1;
            if self.keyframes.wants(self.frame) {
                self.keyframes.insert(self.frame, Keyframe::of(&self.sim));
            }
            if Instant::now() >= deadline {
                break;
            }
        }
        self.frame == target
    }

    /// Runs to `target` without a deadline.
    pub fn seek(&mut self, target: u64) {
        while !self.advance_toward(target, Instant::now() + Duration::from_secs(3600)) {}
    }
}

#[cfg(test)]
mod tests {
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
        tl.seek(30);
        tl.seek(7);
        let mut straight = small(vec![bomb(0.05)]);
        straight.run_steps(14);
        assert_eq!(tl.simulation().fragments.state, straight.fragments.state);
        assert_eq!(tl.simulation().steps(), 14);
        tl.seek(39);
        straight.run_steps(64);
        assert_eq!(tl.simulation().fragments.state, straight.fragments.state);
        assert!(
            tl.keyframes().memory()
                <= 4000 + 2 * tl.keyframes().at_or_before(0).map_or(0, |k| k.1.bytes())
        );
    }

    #[test]
    fn new_bombs_keep_the_keyframes_before_they_act() {
        let mut tl = Timeline::new(small(vec![bomb(0.05)]), 2, 60, 1 << 20);
        tl.seek(50);
        // A second bomb at 0.25 s (frame 15 at 60 fps): keyframes up to ~frame 14 stay.
        let bombs = vec![bomb(0.05), bomb(0.25)];
        let back_to = tl.set_dynamics(bombs.clone(), None);
        assert!((13..15).contains(&back_to), "went back to frame {back_to}");
        tl.seek(50);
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
        assert!(tl.set_dynamics(vec![first, bomb(0.25)], None) <= 3);
    }
}
