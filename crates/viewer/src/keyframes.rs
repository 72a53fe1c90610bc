//! Keyframes: the simulation's progress saved every [`Keyframes::interval`] frames,
//! within a memory budget, so that seeking any frame costs at most `interval − 1`
//! frames of simulation, and a change of bombs re-simulates only from the first time it
//! can matter.
//!
//! A keyframe holds what changes during a run — fragment state (24 bytes per
//! fragment), hit flags (the ball's and each collider's), the bombs spawned so far and
//! the step count — but not the rest geometry nor the given bombs. It is put back with
//! [`Simulation::overwrite`], into a simulation that may have *other* given bombs:
//! that is what makes partial re-simulation possible. Keyframes before
//! [`change_time`] of an edit are bitwise what a fresh run would compute.
//!
//! With the GPU engine a keyframe stays on the device ([`Held::Device`], a
//! [`GpuSnapshot`]): taking and restoring it are buffer copies that never wait for the
//! GPU, which the web cannot do. Frame 0 is always held on the host.

use std::collections::BTreeMap;

use exploder_gpu::GpuSnapshot;
use exploder_sim::fragments::{SpinBlock, StateBlock};
use exploder_sim::{Ball, Bomb, Simulation};

/// Keyframe memory when none is configured: 256 MiB.
pub const DEFAULT_KEYFRAME_BUDGET: usize = 256 << 20;

/// The progress of a simulation at one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Keyframe {
    /// Fragment state by block.
    pub state: Vec<StateBlock>,
    /// Orientation and angular momentum by block (empty without rotation).
    pub spin: Vec<SpinBlock>,
    /// Hit flags by block.
    pub hit: Vec<u8>,
    /// Each collider's hit flags (docs/model.md §8), in scene order.
    pub collider_hits: Vec<Vec<u8>>,
    /// Bombs the ball had spawned.
    pub spawned: Vec<Bomb>,
    /// Steps taken.
    pub steps: u64,
}

impl Keyframe {
    /// The progress of `sim`.
    pub fn of(sim: &Simulation) -> Keyframe {
        Keyframe {
            state: sim.fragments.state.clone(),
            spin: sim.fragments.spin.clone(),
            hit: sim.fragments.hit.clone(),
            collider_hits: sim.colliders().iter().map(|c| c.hit.clone()).collect(),
            spawned: sim.spawned_bombs().to_vec(),
            steps: sim.steps(),
        }
    }

    /// Bytes it takes.
    pub fn bytes(&self) -> usize {
        self.state.len() * size_of::<StateBlock>()
            + self.spin.len() * size_of::<SpinBlock>()
            + self.hit.len()
            + self.collider_hits.iter().map(Vec::len).sum::<usize>()
            + self.spawned.len() * size_of::<Bomb>()
    }

    /// Puts this progress into `sim` (same fragments; its own given bombs and ball).
    pub fn restore_into(&self, sim: &mut Simulation) {
        sim.overwrite(
            &self.state,
            &self.spin,
            Some(&self.hit),
            &self.spawned,
            self.steps,
        );
        // The same colliders as when it was taken: a collider edit drops every keyframe.
        for (k, hit) in self.collider_hits.iter().enumerate() {
            sim.overwrite_collider_hits(k, hit);
        }
    }
}

/// A keyframe where it is kept: on the host (the CPU engine, and frame 0), or on the
/// GPU engine's device.
#[derive(Debug)]
pub enum Held {
    /// Host memory.
    Host(Keyframe),
    /// Device memory.
    Device(GpuSnapshot),
}

impl Held {
    /// Bytes it takes (on the host or on the device).
    pub fn bytes(&self) -> usize {
        match self {
            Held::Host(k) => k.bytes(),
            Held::Device(s) => s.bytes(),
        }
    }
}

/// The earliest time at which going from `old` to `new` bombs and ball can change
/// anything: the earliest start of a bomb that was removed, added or changed, or of
/// the ball if it changed. `+inf` when nothing changed; `−inf` when the bombs that
/// start before that time are not the same sequence (then nothing can be kept).
pub fn change_time(old: (&[Bomb], Option<&Ball>), new: (&[Bomb], Option<&Ball>)) -> f32 {
    let mut t = f32::INFINITY;
    // Bombs present in one list and not the other (as multisets).
    let mut unmatched: Vec<&Bomb> = new.0.iter().collect();
    for b in old.0 {
        match unmatched.iter().position(|n| *n == b) {
            Some(i) => {
                unmatched.swap_remove(i);
            }
            None => t = t.min(b.start),
        }
    }
    for b in unmatched {
        t = t.min(b.start);
    }
    if old.1 != new.1 {
        for ball in [old.1, new.1].into_iter().flatten() {
            t = t.min(ball.start);
        }
    }
    // The bombs that may act before `t` must act in the same order (float sums).
    let before = |list: &[Bomb]| {
        list.iter()
            .filter(|b| b.start < t)
            .copied()
            .collect::<Vec<_>>()
    };
    if before(old.0) != before(new.0) {
        return f32::NEG_INFINITY;
    }
    t
}

/// Keyframes by frame number.
#[derive(Debug)]
pub struct Keyframes {
    map: BTreeMap<u64, Held>,
    interval: u64,
    budget: usize,
    frames: u64,
    /// The largest keyframe seen, in bytes: the spacing assumes every one is as large.
    largest: usize,
}

impl Keyframes {
    /// Room for keyframes of `bytes` each over `frames` frames within `budget` bytes,
    /// starting with the progress at frame 0.
    pub fn new(first: Keyframe, frames: u64, budget: usize) -> Keyframes {
        let mut k = Keyframes {
            interval: 1,
            budget,
            map: BTreeMap::new(),
            frames,
            largest: first.bytes(),
        };
        k.interval = k.interval_for(k.largest, frames);
        k.map.insert(0, Held::Host(first));
        k
    }

    fn interval_for(&self, bytes: usize, frames: u64) -> u64 {
        let total = u128::from(frames.max(1)) * bytes.max(1) as u128;
        total.div_ceil(self.budget.max(1) as u128).max(1) as u64
    }

    /// Frames between keyframes.
    pub fn interval(&self) -> u64 {
        self.interval
    }

    /// The memory budget they were given.
    pub fn budget(&self) -> usize {
        self.budget
    }

    /// How many are held.
    pub fn len(&self) -> usize {
        self.map.len()
    }

    /// True when none is held (never: frame 0 is always kept).
    pub fn is_empty(&self) -> bool {
        self.map.is_empty()
    }

    /// Memory they take, in bytes.
    pub fn memory(&self) -> usize {
        self.map.values().map(Held::bytes).sum()
    }

    /// The latest keyframe at or before `frame`.
    pub fn at_or_before(&self, frame: u64) -> Option<(u64, &Held)> {
        self.map.range(..=frame).next_back().map(|(&f, k)| (f, k))
    }

    /// Whether a keyframe belongs at `frame` and is missing.
    pub fn wants(&self, frame: u64) -> bool {
        frame.is_multiple_of(self.interval) && !self.map.contains_key(&frame)
    }

    /// The next frame after `frame` that takes a keyframe.
    pub fn next_slot(&self, frame: u64) -> u64 {
        (frame / self.interval + 1) * self.interval
    }

    /// Stores the keyframe of `frame`. One larger than any before (spawned bombs grow
    /// them) spaces them out so that they stay within the budget.
    pub fn insert(&mut self, frame: u64, kf: Held) {
        if kf.bytes() > self.largest {
            self.largest = kf.bytes();
            self.respace();
        }
        if frame.is_multiple_of(self.interval) {
            self.map.insert(frame, kf);
        }
    }

    /// Spacing for the largest keyframe over the frames; those off it go. A wider
    /// spacing is a multiple of the old one, so that the keyframes on it stay.
    fn respace(&mut self) {
        let needed = self.interval_for(self.largest, self.frames);
        let interval = match needed > self.interval {
            true => needed.div_ceil(self.interval) * self.interval,
            false => needed,
        };
        if interval != self.interval {
            self.interval = interval;
            self.map.retain(|&f, _| f.is_multiple_of(interval));
        }
    }

    /// Drops every keyframe whose run may have seen something that changed at time
    /// `t` (frame 0 always stays); `seconds_per_frame` and the step `h` convert.
    pub fn invalidate_from(&mut self, t: f32, seconds_per_frame: f64, h: f32) {
        self.map
            .retain(|&f, _| f == 0 || ((f as f64 * seconds_per_frame) as f32 + 2.0 * h) < t);
    }

    /// Keeps frame 0 and the keyframes that `keep` accepts.
    pub fn retain(&mut self, mut keep: impl FnMut(&Held) -> bool) {
        self.map.retain(|&f, k| f == 0 || keep(k));
    }

    /// The animation now has `frames` frames: keyframes past the end go, and the
    /// spacing follows the budget.
    pub fn set_frame_count(&mut self, frames: u64) {
        self.frames = frames.max(1);
        self.respace();
        self.map.retain(|&f, _| f < frames.max(1));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bomb(start: f32) -> Bomb {
        Bomb {
            origin: [0.0; 3],
            start,
            duration: 0.5,
            a: 1.0,
            b: 0.0,
            c: 0.05,
            expansion: 4.0,
        }
    }

    fn keyframe(spawned: usize) -> Keyframe {
        Keyframe {
            state: vec![StateBlock::default(); 10],
            spin: Vec::new(),
            hit: vec![0; 10],
            collider_hits: Vec::new(),
            spawned: vec![bomb(0.0); spawned],
            steps: 0,
        }
    }

    #[test]
    fn larger_keyframes_widen_the_spacing_to_a_multiple_and_keep_the_budget() {
        let small = keyframe(0).bytes();
        let mut k = Keyframes::new(keyframe(0), 100, 10 * small);
        assert_eq!(k.interval(), 10);
        for f in [10, 20, 30, 40] {
            k.insert(f, Held::Host(keyframe(0)));
        }
        // Three times as large (spawned bombs): every 30 frames now, 30 kept, 10, 20, 40 gone.
        let large = keyframe(2 * small / size_of::<Bomb>());
        assert!(large.bytes() > 2 * small);
        k.insert(50, Held::Host(large.clone()));
        assert_eq!(k.interval(), 30);
        assert_eq!(k.len(), 2, "frames 0 and 30");
        assert_eq!(k.at_or_before(49).map(|(f, _)| f), Some(30));
        assert!(!k.wants(50) && k.wants(60));
        k.insert(60, Held::Host(large.clone()));
        k.insert(90, Held::Host(large));
        assert!(k.memory() <= 10 * small + k.at_or_before(0).map_or(0, |(_, h)| h.bytes()));
    }

    #[test]
    fn change_times() {
        let (a, b) = (bomb(0.2), bomb(0.9));
        let mut b2 = b;
        b2.a = 3.0;
        assert_eq!(change_time((&[a, b], None), (&[a, b], None)), f32::INFINITY);
        assert_eq!(change_time((&[a, b], None), (&[a, b2], None)), 0.9);
        assert_eq!(change_time((&[a, b], None), (&[b], None)), 0.2, "removed");
        assert_eq!(
            change_time((&[a], None), (&[a, bomb(0.5)], None)),
            0.5,
            "added"
        );
        let mut moved = a;
        moved.start = 0.1;
        assert_eq!(change_time((&[a, b], None), (&[moved, b], None)), 0.1);
        assert_eq!(
            change_time((&[a, b], None), (&[b, a], None)),
            f32::NEG_INFINITY,
            "other order"
        );
        let ball = Ball {
            position: glam::Vec3::ZERO,
            velocity: glam::Vec3::X,
            radius: 0.2,
            start: 0.4,
            k: 2.0,
            duration: 0.3,
            abc: [1.0, 0.0, 0.05],
            expansion: 4.0,
        };
        assert_eq!(change_time((&[a, b], None), (&[a, b], Some(&ball))), 0.4);
    }
}
