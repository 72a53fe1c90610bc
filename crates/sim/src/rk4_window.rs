//! One RK4 step of every fragment over the bombs planned for the step
//! ([`StageBombs`]), block by block in parallel. CPU twin of
//! `shaders/sim/rk4_window.wesl`.
//!
//! The block body is written once, generic over the lanes ([`Rk4Blocks`]), from the
//! stage sequence [`rk4_stages`] and the force seam
//! [`crate::forces::fragment_acceleration_block`]; [`run_dispatched`] runs it with AVX2
//! or the portable lanes. It computes the operations of the scalar reference
//! [`crate::rk4_step::rk4_fragment`] in the same order, so the results are the same
//! bits (`block_step_equals_scalar_reference_bitwise`).

use rayon::prelude::*;

use crate::blocks::{RestBlock, StateBlock};
use crate::forces::{block_vertices, bomb_sums_block, vertex_mean};
use crate::fragments::Fragments;
use crate::lanes::{LaneKernel, LaneVec3, Lanes, run_dispatched, run_portable};
use crate::reach_grid::NearScratch;
use crate::rk4_step::{Derivative, Motion, rk4_stages};
use crate::stage::{Stage, StageTimes};
use crate::window_plan::StageBombs;

/// One RK4 step of a run of blocks, as a body over lanes.
pub struct Rk4Blocks<'a> {
    /// Rest geometry of the blocks.
    pub rest: &'a [RestBlock],
    /// Their state, advanced in place.
    pub state: &'a mut [StateBlock],
    /// The bombs active at each stage of the step.
    pub bombs: &'a StageBombs,
    /// The step `h`.
    pub h: f32,
}

impl LaneKernel for Rk4Blocks<'_> {
    type Output = ();

    #[inline(always)]
    fn run<L: Lanes>(self) {
        let Self {
            rest,
            state,
            bombs,
            h,
        } = self;
        let mut scratch = NearScratch::default();
        for (r, s) in rest.iter().zip(state.iter_mut()) {
            let y = Motion {
                x: LaneVec3::<L>::from_rows(&s.x),
                u: LaneVec3::<L>::from_rows(&s.u),
            };
            let mut f = BlockMotion {
                rest: r,
                bombs,
                scratch: &mut scratch,
            };
            let y = rk4_stages(y, h, &mut f);
            s.x = y.x.to_rows();
            s.u = y.u.to_rows();
        }
    }
}

/// `f(t, y) = (u, A(t, x))` of the fragments of one block.
struct BlockMotion<'a> {
    rest: &'a RestBlock,
    bombs: &'a StageBombs,
    scratch: &'a mut NearScratch,
}

impl<L: Lanes> Derivative<Motion<LaneVec3<L>>> for BlockMotion<'_> {
    #[inline(always)]
    fn at(&mut self, stage: Stage, y: Motion<LaneVec3<L>>) -> Motion<LaneVec3<L>> {
        let q = block_vertices(self.rest, &y.x);
        let bombs = self.bombs.near(stage, &q, self.scratch);
        Motion {
            x: y.u,
            u: vertex_mean(bomb_sums_block(bombs, &q)),
        }
    }
}

/// Blocks handed to one rayon task: large enough to amortise scheduling.
const BLOCKS_PER_TASK: usize = 256;

/// Advances every fragment by one RK4 step, in parallel, with the widest lanes the
/// CPU has. The result does not depend on the number of threads: each block is
/// computed alone by the same code.
pub fn rk4_window(frags: &mut Fragments, bombs: &StageBombs, st: &StageTimes) {
    let h = st.h;
    let Fragments { rest, state, .. } = frags;
    rest.par_chunks(BLOCKS_PER_TASK)
        .zip(state.par_chunks_mut(BLOCKS_PER_TASK))
        .for_each(|(rest, state)| {
            run_dispatched(Rk4Blocks {
                rest,
                state,
                bombs,
                h,
            })
        });
}

/// [`rk4_window`] on one thread with the portable lanes even where AVX2 exists, so
/// tests can check that both paths give the same bits.
#[doc(hidden)]
pub fn rk4_window_portable(frags: &mut Fragments, bombs: &StageBombs, st: &StageTimes) {
    let Fragments { rest, state, .. } = frags;
    run_portable(Rk4Blocks {
        rest,
        state,
        bombs,
        h: st.h,
    });
}
