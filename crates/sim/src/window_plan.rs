//! Which bombs push during one step, planned once per step before the hot loop. CPU
//! twin of `shaders/sim/window_plan.wesl`.
//!
//! A step from `t` evaluates the acceleration at three times ([`StageTimes`]); for
//! each, [`active_bombs`] (in [`crate::bomb`]) lists the bombs that can push then ([`ActiveBomb`], with fade
//! and reach computed), so the per-fragment loop of [`crate::rk4_window`] has no
//! per-bomb branches.

use crate::bomb::{ActiveBomb, Bomb, active_bombs};
use crate::lanes::{LaneVec3, Lanes};
use crate::reach_grid::{CULL_MIN_BOMBS, NearScratch, ReachGrid};
use crate::stage::{Stage, StageTimes};

/// The active bombs at each stage time of one step.
#[derive(Clone, Debug, Default)]
pub struct StageBombs {
    /// Active at `t`.
    pub t0: Vec<ActiveBomb>,
    /// Active at `t + h/2`.
    pub t_half: Vec<ActiveBomb>,
    /// Active at `t + h`.
    pub t1: Vec<ActiveBomb>,
    /// The reach spheres of the step's bombs, when [`StageBombs::near`] culls.
    grid: ReachGrid,
    culled: bool,
}

impl StageBombs {
    /// Finds the active bombs of every stage (done once per step, before the hot loop).
    pub fn prepare(&mut self, bombs: &[Bomb], st: &StageTimes) {
        active_bombs(bombs, st.t0, &mut self.t0);
        active_bombs(bombs, st.t_half, &mut self.t_half);
        active_bombs(bombs, st.t1, &mut self.t1);
        self.culled = false;
    }

    /// [`StageBombs::prepare`], and with `cull` the index [`StageBombs::near`] culls with.
    pub fn prepare_culled(&mut self, bombs: &[Bomb], st: &StageTimes, cull: bool) {
        self.prepare(bombs, st);
        if cull && self.t0.len().max(self.t_half.len()).max(self.t1.len()) >= CULL_MIN_BOMBS {
            self.grid.build(bombs, st);
            self.culled = true;
        }
    }

    /// The bombs of `stage` that can reach one of the vertices `q` (all lanes), in
    /// bomb order: the others add exactly `+0` to the sums ([`crate::reach_grid`]).
    /// Every active bomb unless prepared with culling.
    #[inline(always)]
    pub fn near<'a, L: Lanes>(
        &'a self,
        stage: Stage,
        q: &[LaneVec3<L>; 3],
        scratch: &'a mut NearScratch,
    ) -> &'a [ActiveBomb] {
        let all = self.at(stage);
        if !self.culled {
            return all;
        }
        self.grid.near(stage, q, all, scratch)
    }

    /// Whether blocks sum only the bombs that can reach them this step.
    pub fn culled(&self) -> bool {
        self.culled
    }

    /// The bombs active at `stage`.
    #[inline(always)]
    pub fn at(&self, stage: Stage) -> &[ActiveBomb] {
        match stage {
            Stage::Start => &self.t0,
            Stage::Half => &self.t_half,
            Stage::End => &self.t1,
        }
    }

    /// True when no bomb pushes anything during the step.
    pub fn all_quiet(&self) -> bool {
        self.t0.is_empty() && self.t_half.is_empty() && self.t1.is_empty()
    }
}
