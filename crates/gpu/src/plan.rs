//! Plans for `rk4_window` (shaders/sim/rk4_window.wesl): several steps in one dispatch over
//! a window of bombs that the host knows.
//!
//! While the host knows every bomb (nothing can have been spawned on the GPU since the
//! last upload, and the ball is off during the steps), one dispatch runs up to
//! [`PLAN_MAX_STEPS`] steps per fragment with the fragment held in registers: state is
//! read and written once per dispatch instead of once per step. The plan lists the
//! bombs that are active at some stage of its steps (the window), in bomb order; the
//! kernel tests each one's activity per stage as `exploder_sim::bomb::active_bombs`
//! does, and an inactive bomb adds exactly nothing.
//!
//! Windows of up to [`UNROLLED_MAX`] bombs run on a pipeline specialised to their
//! count, whose window is written out slot by slot (no loop the driver might leave
//! rolled): every bomb field is then one load shared by all lanes, where a driver may
//! fetch a uniform at a dynamic index lane by lane (docs/performance.md). Real GPUs gain
//! as well: the step stops being bound by memory bandwidth.

use bytemuck::{Pod, Zeroable};
use exploder_sim::Bomb;
use exploder_sim::stage::StageTimes;

// Later steps take the one-step kernel, which gets its times from the host.
use crate::layout::EXACT_STEPS;

/// Steps one plan covers at most.
pub const PLAN_MAX_STEPS: u32 = 64;
/// Bombs one window holds at most. Keep in sync with `PLAN_MAX_BOMBS` in
/// shaders/shared/plan.wesl. Large enough for the bombs that a ball spawns and that are
/// active at once (the shipped ball scene peaks near 400): beyond it a step runs on
/// `rk4_step`, which reads the bomb buffer and is several times slower on software
/// drivers.
pub const PLAN_MAX_BOMBS: usize = 1024;
/// Windows of at most this many bombs get a pipeline specialised to their count.
/// Keep in sync with the window slots of shaders/shared/window.wesl and
/// shaders/shared/bombs_window.wesl.
pub const UNROLLED_MAX: usize = 16;
/// A window grows over later steps to at most this many bombs (or the first step's
/// own count, if larger): every listed bomb is summed at every stage, active or not,
/// so a larger window would buy longer dispatches with wasted terms.
pub const WINDOW_GROWTH_MAX: usize = 8;
/// Bytes of one plan: the header, then [`PLAN_MAX_BOMBS`] [`WindowBomb`]s. Within the
/// 64 KiB uniform binding of wgpu's default limits; a device that allows less runs
/// every step on `rk4_step` (see `SimLimits::new`).
pub const PLAN_BYTES: u64 =
    (size_of::<PlanHeader>() + PLAN_MAX_BOMBS * size_of::<WindowBomb>()) as u64;
const _: () = assert!(
    PLAN_BYTES <= 64 << 10,
    "a plan must fit the default uniform binding"
);

/// One bomb of a window. Keep in sync with `struct WindowBomb` in shaders/shared/plan.wesl.
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
#[repr(C)]
pub struct WindowBomb {
    /// Centre (xyz), then the start time.
    pub origin_start: [f32; 4],
    /// Duration `ε`, then `a`, `b`, `c`.
    pub duration_abc: [f32; 4],
    /// Expansion rate `p` (x; the rest is padding).
    pub expansion: [f32; 4],
}

impl From<&Bomb> for WindowBomb {
    fn from(b: &Bomb) -> Self {
        let [x, y, z] = b.origin;
        Self {
            origin_start: [x, y, z, b.start],
            duration_abc: [b.duration, b.a, b.b, b.c],
            expansion: [b.expansion, 0.0, 0.0, 0.0],
        }
    }
}

/// The header of a plan. Keep in sync with the first fields of `struct StepPlan` in
/// shaders/shared/plan.wesl.
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
#[repr(C)]
pub struct PlanHeader {
    /// Number of the plan's first step.
    pub first_step: u32,
    /// Steps the dispatch takes.
    pub steps: u32,
    /// `h`.
    pub h: f32,
    /// `0.5·h`, as the CPU computes it.
    pub hh: f32,
    /// `h / 6`, as the CPU computes it.
    pub h6: f32,
    /// Bombs in the window.
    pub count: u32,
    /// Padding to 16-byte alignment.
    pub pad: [u32; 2],
}

/// Steps `first_step..first_step + steps` of one dispatch and their bomb window.
#[derive(Clone, Debug, PartialEq)]
pub struct StepPlan {
    /// Number of the first step.
    pub first_step: u32,
    /// Steps covered (at least 1).
    pub steps: u32,
    /// The step `h`.
    pub h: f32,
    /// Indices (into the simulation's bombs, ascending) of the bombs active at some
    /// stage of the steps.
    pub window: Vec<usize>,
    /// Those bombs, in that order.
    pub bombs: Vec<WindowBomb>,
}

/// Whether `bomb` pushes anything at some stage time of a step.
fn pushes_during(bomb: &Bomb, st: &StageTimes) -> bool {
    [st.t0, st.t_half, st.t1]
        .into_iter()
        .any(|t| bomb.pushes_at(t))
}

impl StepPlan {
    /// Plans up to `max_steps` steps from step `first`. The window may grow up to
    /// [`WINDOW_GROWTH_MAX`] bombs (or the first step's own count, if larger), so
    /// inactive bombs cost little. `None` when step `first` has more than [`PLAN_MAX_BOMBS`]
    /// active bombs or its number is too large for exact f32 times: then the one-step
    /// kernel runs it.
    pub fn new(bombs: &[Bomb], first: u64, h: f32, max_steps: u32) -> Option<StepPlan> {
        let max_steps =
            u64::from(max_steps.min(PLAN_MAX_STEPS)).min(EXACT_STEPS.saturating_sub(first + 1));
        if max_steps == 0 {
            return None;
        }
        let mut inside = vec![false; bombs.len()];
        let mut count = 0;
        let mut limit = PLAN_MAX_BOMBS;
        let mut steps = 0;
        let mut added = Vec::new();
        while steps < max_steps {
            let st = StageTimes::of_step(first + steps, h);
            added.clear();
            added.extend((0..bombs.len()).filter(|&k| !inside[k] && pushes_during(&bombs[k], &st)));
            if count + added.len() > limit {
                break;
            }
            for &k in &added {
                inside[k] = true;
            }
            count += added.len();
            if steps == 0 {
                limit = count.max(WINDOW_GROWTH_MAX);
            }
            steps += 1;
        }
        if steps == 0 {
            return None;
        }
        let window: Vec<usize> = (0..bombs.len()).filter(|&k| inside[k]).collect();
        Some(StepPlan {
            first_step: first as u32,
            steps: steps as u32,
            h,
            bombs: window
                .iter()
                .map(|&k| WindowBomb::from(&bombs[k]))
                .collect(),
            window,
        })
    }

    /// Bytes of the plan's header and listed bombs: what [`StepPlan::write_to`] writes.
    pub fn byte_len(&self) -> usize {
        size_of::<PlanHeader>() + self.bombs.len() * size_of::<WindowBomb>()
    }

    /// Writes the plan as the first [`StepPlan::byte_len`] bytes of `struct StepPlan`
    /// into `out` (at least that long); the rest of a slot is left as it is.
    pub fn write_to(&self, out: &mut [u8]) {
        let header = PlanHeader {
            first_step: self.first_step,
            steps: self.steps,
            h: self.h,
            hh: 0.5 * self.h,
            h6: self.h / 6.0,
            count: self.bombs.len() as u32,
            pad: [0; 2],
        };
        let at = size_of::<PlanHeader>();
        out[..at].copy_from_slice(bytemuck::bytes_of(&header));
        let bombs: &[u8] = bytemuck::cast_slice(&self.bombs);
        out[at..at + bombs.len()].copy_from_slice(bombs);
    }

    /// The specialised bomb count of the pipeline to run this plan on (`None`: the
    /// pipeline that reads the count from the plan).
    pub fn unrolled(&self) -> Option<usize> {
        (self.bombs.len() <= UNROLLED_MAX).then_some(self.bombs.len())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bomb(start: f32, duration: f32) -> Bomb {
        Bomb {
            origin: [0.0; 3],
            start,
            duration,
            a: 1.0,
            b: 0.0,
            c: 1.0,
            expansion: f32::INFINITY,
        }
    }

    #[test]
    fn the_window_holds_the_bombs_active_during_its_steps() {
        // h = 0.25: step 0 has t = 0, 0.125, 0.25; step 1 has 0.25, 0.375, 0.5.
        // Bomb 0 is active on [0, 0.3), bomb 1 on [0.3, 1), bomb 2 from t = 2.
        let bombs = [bomb(0.0, 0.3), bomb(0.3, 0.7), bomb(2.0, 1.0)];
        let plan = StepPlan::new(&bombs, 0, 0.25, 2).expect("fits");
        assert_eq!((plan.first_step, plan.steps), (0, 2));
        assert_eq!(plan.window, vec![0, 1]);
        assert_eq!(plan.bombs[1].origin_start[3], 0.3);
        assert_eq!(plan.unrolled(), Some(2));
        // Steps 4..7 (t = 1 to 1.75) are quiet; bomb 2 (p = +inf) pushes from t = 2,
        // the last stage time of step 7.
        let quiet = StepPlan::new(&bombs, 4, 0.25, 3).expect("fits");
        assert_eq!(quiet.steps, 3);
        assert!(quiet.window.is_empty());
        assert_eq!(quiet.unrolled(), Some(0));
        let arriving = StepPlan::new(&bombs, 4, 0.25, 4).expect("fits");
        assert_eq!(arriving.window, vec![2]);
    }

    #[test]
    fn a_bomb_whose_reach_is_still_zero_is_left_out() {
        let mut b = bomb(0.0, 1.0);
        b.expansion = 2.0;
        // Step 0 of h = 0.5 from t = 0: reach 0 at t = 0, but 0.5 at t = 0.25.
        let plan = StepPlan::new(&[b], 0, 0.5, 1).expect("fits");
        assert_eq!(plan.window, vec![0]);
        // A bomb starting exactly at t1 of the last step: reach 0 there, left out.
        let mut late = b;
        late.start = 0.5;
        let plan = StepPlan::new(&[late], 0, 0.5, 1).expect("fits");
        assert!(plan.window.is_empty());
    }

    #[test]
    fn a_window_stops_growing_past_its_growth_limit() {
        // Bomb k starts at step k (h = 1): each step adds one bomb.
        let bombs: Vec<Bomb> = (0..20).map(|k| bomb(k as f32 + 0.25, 100.0)).collect();
        let plan = StepPlan::new(&bombs, 0, 1.0, 64).expect("fits");
        assert_eq!(plan.window.len(), WINDOW_GROWTH_MAX);
        assert_eq!(plan.steps, WINDOW_GROWTH_MAX as u32);
        assert_eq!(plan.unrolled(), Some(WINDOW_GROWTH_MAX));
        // The first step's own count may exceed it: then the window does not grow, and
        // is unrolled up to UNROLLED_MAX bombs.
        let many = vec![bomb(0.0, 100.0); 12];
        let mut more = many.clone();
        more.push(bomb(3.5, 100.0));
        let plan = StepPlan::new(&more, 0, 1.0, 64).expect("fits");
        assert_eq!((plan.window.len(), plan.steps), (12, 3));
        assert_eq!(plan.unrolled(), Some(12));
        let crowd = vec![bomb(0.0, 100.0); UNROLLED_MAX + 1];
        let plan = StepPlan::new(&crowd, 0, 1.0, 64).expect("fits");
        assert_eq!(
            (plan.window.len(), plan.unrolled()),
            (UNROLLED_MAX + 1, None)
        );
        let too_many = vec![bomb(0.0, 100.0); PLAN_MAX_BOMBS + 1];
        assert!(StepPlan::new(&too_many, 0, 1.0, 64).is_none());
    }

    #[test]
    fn plans_are_capped_and_serialised_at_their_offsets() {
        let bombs = [bomb(0.0, 100.0)];
        let plan = StepPlan::new(&bombs, 3, 0.01, 1000).expect("fits");
        assert_eq!(plan.steps, PLAN_MAX_STEPS);
        let mut bytes = vec![0u8; PLAN_BYTES as usize];
        plan.write_to(&mut bytes);
        // A full window fills the slot to its last byte.
        let mut full_bombs = vec![bomb(0.0, 100.0); PLAN_MAX_BOMBS];
        full_bombs[PLAN_MAX_BOMBS - 1].c = 7.0;
        let full = StepPlan::new(&full_bombs, 0, 0.01, 1).expect("fits");
        assert_eq!(full.bombs.len(), PLAN_MAX_BOMBS);
        assert_eq!((plan.byte_len(), full.byte_len() as u64), (80, PLAN_BYTES));
        let mut slot = vec![0u8; PLAN_BYTES as usize];
        full.write_to(&mut slot);
        let last: WindowBomb = bytemuck::pod_read_unaligned(&slot[slot.len() - 48..]);
        assert_eq!(last.duration_abc[3], 7.0);
        let header: PlanHeader = bytemuck::pod_read_unaligned(&bytes[..32]);
        assert_eq!((header.first_step, header.steps, header.count), (3, 64, 1));
        assert_eq!(header.h6, 0.01f32 / 6.0);
        let first: WindowBomb = bytemuck::pod_read_unaligned(&bytes[32..80]);
        assert_eq!(first.expansion[0], f32::INFINITY);
        // Near 2^24 the plan stops where f32 step numbers stop being exact.
        let late = StepPlan::new(&bombs, (1 << 24) - 3, 0.01, 64).expect("fits");
        assert_eq!(late.steps, 2);
        assert!(StepPlan::new(&bombs, (1 << 24) - 1, 0.01, 64).is_none());
    }
}
