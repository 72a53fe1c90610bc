//! One classical RK4 step (docs/model.md §3): the stage sequence, written once for every state
//! type ([`rk4_stages`]), and the scalar reference of one step of one fragment
//! ([`rk4_fragment`]). CPU twin of `shaders/sim/rk4_step.wesl`.
//!
//! With `y = (x, u)` and `f(t, y) = (u, A(t, x))`:
//! `k1 = f(t, y)`, `k2 = f(t + h/2, y + h/2·k1)`, `k3 = f(t + h/2, y + h/2·k2)`,
//! `k4 = f(t + h, y + h·k3)`, `y ← y + h/6·(k1 + 2k2 + 2k3 + k4)`.

use std::ops::{Add, Mul};

use glam::Vec3;

use crate::bomb::Bomb;
use crate::forces::fragment_acceleration;
use crate::stage::{Stage, StageTimes};

/// The state `y = (x, u)` of a translating fragment (or of a block of them), and its
/// derivative `(x', u')`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion<V> {
    /// Displacement `x` (in a derivative: `x' = u`).
    pub x: V,
    /// Velocity `u` (in a derivative: `u' = A`).
    pub u: V,
}

impl<V: Add<Output = V>> Add for Motion<V> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self {
            x: self.x + o.x,
            u: self.u + o.u,
        }
    }
}

impl<V: Mul<f32, Output = V>> Mul<f32> for Motion<V> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: f32) -> Self {
        Self {
            x: self.x * s,
            u: self.u * s,
        }
    }
}

/// The right-hand side `f(t, y)` of the equation of motion, at a stage's time.
///
/// Closures implement it (the scalar reference uses one). SIMD bodies implement it
/// on a struct with an `#[inline(always)]` method instead, so that it is compiled
/// inside the dispatching function with its target features (see [`crate::lanes`]).
pub trait Derivative<Y> {
    /// `y'` at the time of `stage`.
    fn at(&mut self, stage: Stage, y: Y) -> Y;
}

impl<Y, F: FnMut(Stage, Y) -> Y> Derivative<Y> for F {
    #[inline(always)]
    fn at(&mut self, stage: Stage, y: Y) -> Y {
        self(stage, y)
    }
}

/// One RK4 step of `y` with step `h`. The one stage sequence of the CPU: the scalar
/// reference and every SIMD body call it, so they compute the same operations in the
/// same order.
#[inline(always)]
pub fn rk4_stages<Y>(y: Y, h: f32, f: &mut impl Derivative<Y>) -> Y
where
    Y: Copy + Add<Output = Y> + Mul<f32, Output = Y>,
{
    let hh = 0.5 * h;
    let k1 = f.at(Stage::Start, y);
    let k2 = f.at(Stage::Half, y + k1 * hh);
    let k3 = f.at(Stage::Half, y + k2 * hh);
    let k4 = f.at(Stage::End, y + k3 * h);
    y + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0)
}

/// Scalar reference: one RK4 step of one fragment with rest vertices `rest`,
/// displacement `x` and velocity `u`; returns the new `(x, u)`.
pub fn rk4_fragment(
    bombs: &[Bomb],
    st: &StageTimes,
    rest: &[Vec3; 3],
    x: Vec3,
    u: Vec3,
) -> (Vec3, Vec3) {
    let mut f = |stage, y: Motion<Vec3>| Motion {
        x: y.u,
        u: fragment_acceleration(bombs, st.at(stage), rest, y.x),
    };
    let y = rk4_stages(Motion { x, u }, st.h, &mut f);
    (y.x, y.u)
}
