//! One classical RK4 step of every fragment (SPEC §3). CPU twin of `shaders/rk4_step.wgsl`.
//!
//! With `y = (x, u)` and `f(t, y) = (u, A(t, x))`:
//! `k1 = f(t, y)`, `k2 = f(t + h/2, y + h/2·k1)`, `k3 = f(t + h/2, y + h/2·k2)`,
//! `k4 = f(t + h, y + h·k3)`, `y ← y + h/6·(k1 + 2k2 + 2k3 + k4)`.

use glam::Vec3;
use rayon::prelude::*;

use crate::accel::{ActiveBomb, accel_block, fragment_acceleration};
use crate::bomb::Bomb;
use crate::fragments::{Fragments, RestBlock, StateBlock};
use crate::lanes::{F8, V8, axpy};

/// The three times at which one step from `t` evaluates the acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StageTimes {
    /// `t`.
    pub t0: f32,
    /// `t + h/2`.
    pub t_half: f32,
    /// `t + h`, computed as `(s + 1)·h` (SPEC §3: time is a product, not a sum).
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
}

/// Scalar reference: one RK4 step of one fragment, written like the shader.
pub fn rk4_fragment(
    bombs: &[Bomb],
    st: &StageTimes,
    rest: &[Vec3; 3],
    x: Vec3,
    u: Vec3,
) -> (Vec3, Vec3) {
    let h = st.h;
    let hh = 0.5 * h;
    let k1x = u;
    let k1u = fragment_acceleration(bombs, st.t0, rest, x);
    let k2x = u + k1u * hh;
    let k2u = fragment_acceleration(bombs, st.t_half, rest, x + k1x * hh);
    let k3x = u + k2u * hh;
    let k3u = fragment_acceleration(bombs, st.t_half, rest, x + k2x * hh);
    let k4x = u + k3u * h;
    let k4u = fragment_acceleration(bombs, st.t1, rest, x + k3x * h);
    let h6 = h / 6.0;
    let x1 = x + (k1x + k2x * 2.0 + k3x * 2.0 + k4x) * h6;
    let u1 = u + (k1u + k2u * 2.0 + k3u * 2.0 + k4u) * h6;
    (x1, u1)
}

/// The active bombs at each stage time of one step.
#[derive(Clone, Debug, Default)]
pub struct StageBombs {
    /// Active at `t`.
    pub t0: Vec<ActiveBomb>,
    /// Active at `t + h/2`.
    pub t_half: Vec<ActiveBomb>,
    /// Active at `t + h`.
    pub t1: Vec<ActiveBomb>,
}

impl StageBombs {
    /// Finds the active bombs of every stage (done once per step, before the hot loop).
    pub fn prepare(&mut self, bombs: &[Bomb], st: &StageTimes) {
        crate::accel::active_bombs(bombs, st.t0, &mut self.t0);
        crate::accel::active_bombs(bombs, st.t_half, &mut self.t_half);
        crate::accel::active_bombs(bombs, st.t1, &mut self.t1);
    }

    /// True when no bomb pushes anything during the step.
    pub fn all_quiet(&self) -> bool {
        self.t0.is_empty() && self.t_half.is_empty() && self.t1.is_empty()
    }
}

/// One RK4 step of one block, by the same operations as [`rk4_fragment`].
#[inline(always)]
fn rk4_block_body(rest: &RestBlock, s: &mut StateBlock, b: &StageBombs, h: f32) {
    let hh = 0.5 * h;
    let x: V8 = s.x.map(F8);
    let u: V8 = s.u.map(F8);
    let k1x = u;
    let k1u = accel_block(rest, &x, &b.t0);
    let k2x = axpy(&u, &k1u, hh);
    let k2u = accel_block(rest, &axpy(&x, &k1x, hh), &b.t_half);
    let k3x = axpy(&u, &k2u, hh);
    let k3u = accel_block(rest, &axpy(&x, &k2x, hh), &b.t_half);
    let k4x = axpy(&u, &k3u, h);
    let k4u = accel_block(rest, &axpy(&x, &k3x, h), &b.t1);
    let h6 = h / 6.0;
    for c in 0..3 {
        s.x[c] = (x[c] + (k1x[c] + k2x[c] * 2.0 + k3x[c] * 2.0 + k4x[c]) * h6).0;
        s.u[c] = (u[c] + (k1u[c] + k2u[c] * 2.0 + k3u[c] * 2.0 + k4u[c]) * h6).0;
    }
}

/// Runs the step over a run of blocks. Compiled several times for different SIMD
/// widths and picked at run time, so the same binary runs on any x86-64 or aarch64 CPU
/// and uses AVX2 where there is one. Only the instruction selection differs: IEEE
/// `+ − × ÷ √` give the same bits on every version (no FMA contraction happens in Rust).
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx", "aarch64+neon"))]
fn rk4_blocks(rest: &[RestBlock], state: &mut [StateBlock], b: &StageBombs, h: f32) {
    for (r, s) in rest.iter().zip(state.iter_mut()) {
        rk4_block_body(r, s, b, h);
    }
}

/// [`rk4_step`] through the portable `F8` path even where AVX2 exists, so tests can
/// check that both paths give the same bits.
#[doc(hidden)]
pub fn rk4_step_portable(frags: &mut Fragments, bombs: &StageBombs, st: &StageTimes) {
    let Fragments { rest, state, .. } = frags;
    rk4_blocks(rest, state, bombs, st.h);
}

/// Runs [`crate::rk4_avx2::rk4_blocks`] where the CPU has AVX2, else the portable path.
#[cfg(target_arch = "x86_64")]
fn rk4_blocks_dispatch(rest: &[RestBlock], state: &mut [StateBlock], b: &StageBombs, h: f32) {
    if std::arch::is_x86_feature_detected!("avx2") {
        #[allow(unsafe_code)]
        // SAFETY: the CPU supports AVX2, checked on the line above.
        unsafe {
            crate::rk4_avx2::rk4_blocks(rest, state, b, h)
        }
    } else {
        rk4_blocks(rest, state, b, h)
    }
}

/// The portable path on every other architecture.
#[cfg(not(target_arch = "x86_64"))]
fn rk4_blocks_dispatch(rest: &[RestBlock], state: &mut [StateBlock], b: &StageBombs, h: f32) {
    rk4_blocks(rest, state, b, h)
}

/// Blocks handed to one rayon task: large enough to amortise scheduling.
const BLOCKS_PER_TASK: usize = 256;

/// Advances every fragment by one RK4 step, in parallel. The result does not depend
/// on the number of threads: each block is computed alone by the same code.
pub fn rk4_step(frags: &mut Fragments, bombs: &StageBombs, st: &StageTimes) {
    let h = st.h;
    let Fragments { rest, state, .. } = frags;
    rest.par_chunks(BLOCKS_PER_TASK)
        .zip(state.par_chunks_mut(BLOCKS_PER_TASK))
        .for_each(|(r, s)| rk4_blocks_dispatch(r, s, bombs, h));
}
