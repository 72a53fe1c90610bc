//! One RK4 step of every fragment with the rigid extensions of docs/model.md §5 on, block by
//! block in parallel, optionally followed in registers by the ground contact (when no
//! ball contact comes between). CPU twin of `shaders/sim/rigid_window.wesl`.
//!
//! Two block bodies over lanes, each written once from the generic math of
//! [`crate::rigid_step`] and run by [`run_dispatched`]: [`SpinBlocks`] with rotation
//! (13 numbers per fragment) and [`MovingBlocks`] without (gravity, drag, mass ∝ area
//! on `(x, u)`, vertices exactly `r_j + x`). They compute the operations of the scalar
//! references [`crate::rigid_step::rigid_fragment`] and
//! [`crate::rigid_step::moving_fragment`] in the same order: the same bits.

use rayon::prelude::*;

use crate::blocks::{BodyBlock, RestBlock, SpinBlock, StateBlock};
use crate::forces::{block_vertices, bomb_sums_block, vertex_mean};
use crate::fragments::Fragments;
use crate::ground_contact::{GroundStep, ground_block};
use crate::lanes::{LANES, LaneKernel, LaneVec3, Lanes, run_dispatched, run_portable};
use crate::physics::Physics;
use crate::pose::{Body, Pose, unit};
use crate::reach_grid::NearScratch;
use crate::rigid_step::{Rigid, WholeForces, centroid_rate, rigid_rates};
use crate::rk4_step::{Derivative, Motion, rk4_stages};
use crate::spin_cap::{cap_step_end, limit_turn};
use crate::stage::{Stage, StageTimes};
use crate::window_plan::StageBombs;

/// What every block of a step shares.
#[derive(Clone, Copy)]
pub struct StepConsts<'a> {
    /// The bombs active at each stage of the step.
    pub bombs: &'a StageBombs,
    /// The step `h`.
    pub h: f32,
    /// Gravity, drag and the angular speed cap.
    pub forces: WholeForces,
    /// The ground, when its contact runs inside the block loop.
    pub ground: Option<GroundStep>,
}

/// One step of a run of rotating blocks, as a body over lanes.
pub struct SpinBlocks<'a> {
    /// Rest geometry.
    pub rest: &'a [RestBlock],
    /// `s_i` and `J⁻¹`.
    pub body: &'a [BodyBlock],
    /// `x`, `u`, advanced in place.
    pub state: &'a mut [StateBlock],
    /// `q`, `ℓ`, advanced in place.
    pub spin: &'a mut [SpinBlock],
    /// The step's bombs, forces and ground.
    pub step: StepConsts<'a>,
}

/// The rigid constants of a block as lanes.
#[inline(always)]
fn block_body<L: Lanes>(r: &RestBlock, b: &BodyBlock) -> Body<L> {
    let r = &r.r;
    let j = &b.jinv;
    Body::new(
        &[
            LaneVec3::from_rows(&[r[0], r[1], r[2]]),
            LaneVec3::from_rows(&[r[3], r[4], r[5]]),
            LaneVec3::from_rows(&[r[6], r[7], r[8]]),
        ],
        L::from_row(b.s),
        [
            L::from_row(j[0]),
            L::from_row(j[1]),
            L::from_row(j[2]),
            L::from_row(j[3]),
            L::from_row(j[4]),
            L::from_row(j[5]),
        ],
    )
}

impl LaneKernel for SpinBlocks<'_> {
    type Output = ();

    #[inline(always)]
    fn run<L: Lanes>(self) {
        let Self {
            rest,
            body,
            state,
            spin,
            step,
        } = self;
        let mut scratch = NearScratch::default();
        for (((r, b), s), sp) in rest
            .iter()
            .zip(body)
            .zip(state.iter_mut())
            .zip(spin.iter_mut())
        {
            let fb = block_body::<L>(r, b);
            let q = &sp.q;
            let y = Rigid {
                x: LaneVec3::<L>::from_rows(&s.x),
                u: LaneVec3::from_rows(&s.u),
                q: [
                    L::from_row(q[0]),
                    L::from_row(q[1]),
                    L::from_row(q[2]),
                    L::from_row(q[3]),
                ],
                l: LaneVec3::from_rows(&sp.l),
            };
            let mut f = SpinRates {
                body: &fb,
                forces: &step.forces,
                bombs: step.bombs,
                scratch: &mut scratch,
            };
            let start = y.q;
            let y = rk4_stages(y, step.h, &mut f);
            let (q, turned) = limit_turn(start, unit(y.q), &step.forces.turn);
            let (l, cap) = cap_step_end(q, &fb.jinv, y.l, step.forces.spin_cap);
            s.x = y.x.to_rows();
            s.u = y.u.to_rows();
            sp.q = [q[0].to_row(), q[1].to_row(), q[2].to_row(), q[3].to_row()];
            sp.l = l.to_rows();
            count_capped(
                &mut sp.capped,
                cap.below_mask(1.0) | (L::splat(0.0) - turned).below_mask(0.0),
            );
            if let Some(gs) = step
                .ground
                .as_ref()
                .filter(|gs| near(&fb, y.x, gs.height) != 0)
            {
                let p = Pose::new(&fb, y.x, q).vertices();
                let below = p[0].0[1].below_mask(gs.height)
                    | p[1].0[1].below_mask(gs.height)
                    | p[2].0[1].below_mask(gs.height);
                if below != 0 {
                    ground_block(gs, r, Some(b), s, Some(sp), below);
                }
            }
        }
    }
}

/// Adds 1 to the cap count of every lane whose bit is set in `lanes`.
#[inline(always)]
pub(crate) fn count_capped(capped: &mut [f32; LANES], lanes: u8) {
    if lanes != 0 {
        for (lane, c) in capped.iter_mut().enumerate() {
            if lanes & (1 << lane) != 0 {
                *c += 1.0;
            }
        }
    }
}

/// The lanes whose fragment may have a vertex below `height`, cheaper than posing
/// the vertices: its centroid is no higher above the plane than `|R ρ_j| = |ρ_j| ≤
/// √Σ|ρ_j|²` (+1 % and an absolute margin far above the rounding of `c + R ρ`).
#[inline(always)]
fn near<L: Lanes>(fb: &Body<L>, x: LaneVec3<L>, height: f32) -> u8 {
    let reach2 = fb.rho.iter().fold(L::splat(0.0), |a, r| a + r.dot(*r));
    let margin = 1e-5 * height.abs().max(1.0);
    let above = (fb.m.0[1] + x.0[1]) - L::splat(height + margin);
    above.below_mask(0.0) | (above * above - reach2 * L::splat(1.01)).below_mask(0.0)
}

/// `y' = f(t, y)` of the rotating fragments of one block.
struct SpinRates<'a, L> {
    body: &'a Body<L>,
    forces: &'a WholeForces,
    bombs: &'a StageBombs,
    scratch: &'a mut NearScratch,
}

impl<L: Lanes> Derivative<Rigid<L>> for SpinRates<'_, L> {
    #[inline(always)]
    fn at(&mut self, stage: Stage, y: Rigid<L>) -> Rigid<L> {
        let pose = Pose::new(self.body, y.x, y.q);
        let q = pose.vertices();
        let g = bomb_sums_block(self.bombs.near(stage, &q, self.scratch), &q);
        rigid_rates(self.body, self.forces, &y, &pose, g)
    }
}

/// One step of a run of translating blocks with gravity, drag or mass ∝ area, as a
/// body over lanes.
pub struct MovingBlocks<'a> {
    /// Rest geometry.
    pub rest: &'a [RestBlock],
    /// `s_i` with mass ∝ area; empty with uniform mass (`s = 1`).
    pub body: &'a [BodyBlock],
    /// `x`, `u`, advanced in place.
    pub state: &'a mut [StateBlock],
    /// The step's bombs, forces and ground.
    pub step: StepConsts<'a>,
}

impl LaneKernel for MovingBlocks<'_> {
    type Output = ();

    #[inline(always)]
    fn run<L: Lanes>(self) {
        let Self {
            rest,
            body,
            state,
            step,
        } = self;
        let mut scratch = NearScratch::default();
        for (i, (r, s)) in rest.iter().zip(state.iter_mut()).enumerate() {
            let b = body.get(i);
            let mass = match b {
                Some(b) => L::from_row(b.s),
                None => L::splat(1.0),
            };
            let y = Motion {
                x: LaneVec3::<L>::from_rows(&s.x),
                u: LaneVec3::from_rows(&s.u),
            };
            let mut f = MovingRates {
                rest: r,
                s: mass,
                forces: &step.forces,
                bombs: step.bombs,
                scratch: &mut scratch,
            };
            let y = rk4_stages(y, step.h, &mut f);
            s.x = y.x.to_rows();
            s.u = y.u.to_rows();
            if let Some(gs) = &step.ground {
                let [_, xy, _] = y.x.0;
                let mut below = 0;
                for j in 0..3 {
                    below |= (L::from_row(r.r[3 * j + 1]) + xy).below_mask(gs.height);
                }
                if below != 0 {
                    ground_block(gs, r, b, s, None, below);
                }
            }
        }
    }
}

/// `f(t, y) = (u, (s·A + g) − k_d·u)` of the translating fragments of one block.
struct MovingRates<'a, L> {
    rest: &'a RestBlock,
    s: L,
    forces: &'a WholeForces,
    bombs: &'a StageBombs,
    scratch: &'a mut NearScratch,
}

impl<L: Lanes> Derivative<Motion<LaneVec3<L>>> for MovingRates<'_, L> {
    #[inline(always)]
    fn at(&mut self, stage: Stage, y: Motion<LaneVec3<L>>) -> Motion<LaneVec3<L>> {
        let q = block_vertices(self.rest, &y.x);
        let a = vertex_mean(bomb_sums_block(
            self.bombs.near(stage, &q, self.scratch),
            &q,
        ));
        Motion {
            x: y.u,
            u: centroid_rate(a, y.u, self.s, self.forces),
        }
    }
}

/// Blocks handed to one rayon task: large enough to amortise scheduling.
const BLOCKS_PER_TASK: usize = 256;

/// Advances every fragment by one RK4 step with the extensions on (docs/model.md §5), in
/// parallel, with the widest lanes the CPU has; with `step.ground` the ground contact
/// of each block follows its RK4 step. Thread count does not change the result.
pub fn rigid_window(frags: &mut Fragments, step: StepConsts<'_>) {
    for_each_run(frags, step, |k| match k {
        Run::Spin(k) => run_dispatched(k),
        Run::Moving(k) => run_dispatched(k),
    });
}

/// [`rigid_window`] with the portable lanes even where AVX2 exists, so tests can check
/// that both paths give the same bits.
#[doc(hidden)]
pub fn rigid_window_portable(frags: &mut Fragments, step: StepConsts<'_>) {
    for_each_run(frags, step, |k| match k {
        Run::Spin(k) => run_portable(k),
        Run::Moving(k) => run_portable(k),
    });
}

/// A run of blocks for one task.
enum Run<'a> {
    Spin(SpinBlocks<'a>),
    Moving(MovingBlocks<'a>),
}

/// Splits the blocks into runs of [`BLOCKS_PER_TASK`] and hands each to `body` in
/// parallel.
fn for_each_run(frags: &mut Fragments, step: StepConsts<'_>, body: impl Fn(Run<'_>) + Sync) {
    let Fragments {
        rest,
        state,
        spin,
        body: consts,
        ..
    } = frags;
    let consts: &[BodyBlock] = consts;
    let range = |i: usize, len: usize| i * BLOCKS_PER_TASK..i * BLOCKS_PER_TASK + len;
    if spin.is_empty() {
        state
            .par_chunks_mut(BLOCKS_PER_TASK)
            .enumerate()
            .for_each(|(i, state)| {
                let at = range(i, state.len());
                body(Run::Moving(MovingBlocks {
                    rest: &rest[at.clone()],
                    body: consts.get(at).unwrap_or(&[]),
                    state,
                    step,
                }))
            });
    } else {
        state
            .par_chunks_mut(BLOCKS_PER_TASK)
            .zip(spin.par_chunks_mut(BLOCKS_PER_TASK))
            .enumerate()
            .for_each(|(i, (state, spin))| {
                let at = range(i, state.len());
                body(Run::Spin(SpinBlocks {
                    rest: &rest[at.clone()],
                    body: &consts[at],
                    state,
                    spin,
                    step,
                }))
            });
    }
}

/// The step constants of `StageTimes` `st` (convenience for callers and tests).
pub fn step_consts<'a>(
    bombs: &'a StageBombs,
    st: &StageTimes,
    physics: &Physics,
    ground: Option<GroundStep>,
) -> StepConsts<'a> {
    StepConsts {
        bombs,
        h: st.h,
        forces: WholeForces::of(physics, st.h),
        ground,
    }
}
