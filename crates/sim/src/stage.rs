//! The stage times of one RK4 step (docs/model.md §3): a step from `t` evaluates the
//! acceleration at `t`, `t + h/2` (twice) and `t + h`.

/// One of the three times at which an RK4 step evaluates the acceleration (docs/model.md §3):
/// stage 1 at `t`, stages 2 and 3 at `t + h/2`, stage 4 at `t + h`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// `t`.
    Start,
    /// `t + h/2`.
    Half,
    /// `t + h`.
    End,
}

/// The three times at which one step from `t` evaluates the acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StageTimes {
    /// `t`.
    pub t0: f32,
    /// `t + h/2`.
    pub t_half: f32,
    /// `t + h`, computed as `(s + 1)·h` (docs/model.md §3: time is a product, not a sum).
    pub t1: f32,
    /// The step `h`.
    pub h: f32,
}

impl StageTimes {
    /// The stage times of step number `s` (0-based) with step `h`.
    pub fn of_step(s: u64, h: f32) -> Self {
        let t0 = s as f32 * h;
        Self {
            t0,
            t_half: t0 + 0.5 * h,
            t1: (s + 1) as f32 * h,
            h,
        }
    }

    /// The time of `stage`.
    #[inline(always)]
    pub fn at(&self, stage: Stage) -> f32 {
        match stage {
            Stage::Start => self.t0,
            Stage::Half => self.t_half,
            Stage::End => self.t1,
        }
    }
}
