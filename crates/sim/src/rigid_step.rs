//! One RK4 step of a rigid fragment (docs/model.md §5.3–5.4): the 13-number state
//! ([`Rigid`]), its derivative ([`rigid_rates`]) and the scalar reference of one step
//! of one fragment ([`rigid_fragment`]); and the rotation-off case with gravity, drag
//! or mass ∝ area ([`moving_fragment`]). CPU twin of `shaders/sim/rigid_step.wesl`.
//!
//! The math is written once, generic over [`Real`] (`f32` here, the lanes in
//! [`crate::rigid_window`]), so the scalar reference and the SIMD body compute the
//! same IEEE operations in the same order (`tests/simd_parity.rs` checks the bits):
//!
//! ```text
//! m = ((r0 + r1) + r2)·(1/3),  ρ_j = r_j − m,  q̂ = q·(1/|q|),  R = R(q̂)
//! d_j = R ρ_j,  c = m + x,  p_j = c + d_j,  G_j = bomb sums at p_j
//! x' = u
//! u' = (s·(((G0 + G1) + G2)·(1/3)) + g) − k_d·u
//! ℓ' = s·(((d0×G0 + d1×G1) + d2×G2)·(1/3)) − k_a·ℓ
//! ω  = R·(J⁻¹·(Rᵀ·ℓ))
//! q' = ((q̂.w·ω + ω×q̂.xyz)·½,  (ω·q̂.xyz)·(−½))
//! ```
//!
//! After the step `q ← q̂`, the turn limit ([`limit_turn`]: at most `ω_cap·h` from the
//! step's start) and the angular speed cap (docs/model.md §5.6, [`cap_spin`]):
//!
//! ```text
//! ω = R(q)·(J⁻¹·(R(q)ᵀ·ℓ)),  f = min(ω_cap / √(ω·ω), 1) where ω·ω > ω_cap², else 1,  ℓ ← ℓ·f
//! ```

use std::ops::{Add, Mul};

use glam::Vec3;

use crate::bomb::Bomb;
use crate::forces::{bomb_sums, fragment_acceleration, vertex_mean};
use crate::lanes::{LaneVec3, Real};
use crate::physics::Physics;
use crate::pose::{Body, Pose, V3, unit, v3, vec3, world_inverse_inertia};
use crate::rk4_step::{Motion, rk4_stages};
use crate::spin_cap::{TurnLimit, cap_step_end, limit_turn};
use crate::stage::{Stage, StageTimes};

/// The state `y = (x, u, q, ℓ)` of a rigid fragment (or a block of them), and its
/// derivative. `q` is `(x, y, z, w)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rigid<R> {
    /// Displacement of the centroid.
    pub x: V3<R>,
    /// Velocity of the centroid.
    pub u: V3<R>,
    /// Orientation quaternion (not necessarily unit inside a step).
    pub q: [R; 4],
    /// Angular momentum per unit mass.
    pub l: V3<R>,
}

impl<R: Real> Add for Rigid<R> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        let (a, b) = (self.q, o.q);
        Self {
            x: self.x + o.x,
            u: self.u + o.u,
            q: [a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3]],
            l: self.l + o.l,
        }
    }
}

impl<R: Real> Mul<f32> for Rigid<R> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: f32) -> Self {
        let (q, k) = (self.q, R::splat(s));
        Self {
            x: self.x * s,
            u: self.u * s,
            q: [q[0] * k, q[1] * k, q[2] * k, q[3] * k],
            l: self.l * s,
        }
    }
}

/// What a rigid step applies to a fragment as a whole: gravity `g`, drag `k_d` and
/// angular drag `k_a` (docs/model.md §5.4), and the angular speed cap `ω_cap` (§5.6).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WholeForces {
    /// `g`.
    pub gravity: [f32; 3],
    /// `k_d`.
    pub drag: f32,
    /// `k_a`.
    pub angular_drag: f32,
    /// `ω_cap` ([`Physics::spin_cap`]); rotation only.
    pub spin_cap: f32,
    /// The most one step may turn a fragment, `ω_cap·h`; rotation only.
    pub turn: TurnLimit,
}

impl WholeForces {
    /// The whole-fragment terms of `physics` for steps of size `h`.
    pub fn of(p: &Physics, h: f32) -> Self {
        Self {
            gravity: p.gravity,
            drag: p.drag,
            angular_drag: p.angular_drag,
            spin_cap: p.spin_cap(h),
            turn: TurnLimit::of(p, h),
        }
    }
}

/// `u' = (s·A + g) − k_d·u`: the centroid's acceleration from the bombs' mean `a`.
#[inline(always)]
pub fn centroid_rate<R: Real>(a: V3<R>, u: V3<R>, s: R, k: &WholeForces) -> V3<R> {
    (a.scale(s) + V3::splat(k.gravity)) - u.scale(R::splat(k.drag))
}

/// `y' = f(t, y)` of a rigid fragment at pose `pose` (of `y`) with the per-vertex bomb
/// sums `g` at its vertices (docs/model.md §5.3).
#[inline(always)]
pub fn rigid_rates<R: Real>(
    body: &Body<R>,
    k: &WholeForces,
    y: &Rigid<R>,
    pose: &Pose<R>,
    g: [V3<R>; 3],
) -> Rigid<R> {
    let d = &pose.d;
    let torque = vertex_mean([d[0].cross(g[0]), d[1].cross(g[1]), d[2].cross(g[2])]);
    let l_rate = torque.scale(body.s) - y.l.scale(R::splat(k.angular_drag));
    let omega = world_inverse_inertia(&pose.rot, &body.jinv, y.l);
    let [qx, qy, qz, qw] = pose.qhat;
    let v = LaneVec3([qx, qy, qz]);
    let (half, minus_half) = (R::splat(0.5), R::splat(-0.5));
    let qv = (omega.scale(qw) + omega.cross(v)).scale(half);
    Rigid {
        x: y.u,
        u: centroid_rate(vertex_mean(g), y.u, body.s, k),
        q: [qv.0[0], qv.0[1], qv.0[2], omega.dot(v) * minus_half],
        l: l_rate,
    }
}

/// Scalar reference: one RK4 step of one rigid fragment with constants `body` under
/// `bombs` and the whole-fragment forces `k`; `q` is renormalised after the step, its
/// turn limited and `ℓ` capped to angular speed `k.spin_cap` (docs/model.md §5.6).
/// Returns the state and whether the limit or the cap acted.
pub fn rigid_fragment(
    bombs: &[Bomb],
    st: &StageTimes,
    body: &Body<f32>,
    k: &WholeForces,
    y: Rigid<f32>,
) -> (Rigid<f32>, bool) {
    let mut f = |stage: Stage, y: Rigid<f32>| {
        let pose = Pose::new(body, y.x, y.q);
        let p = pose.vertices().map(vec3);
        let g = bomb_sums(bombs, st.at(stage), &p).map(v3);
        rigid_rates(body, k, &y, &pose, g)
    };
    let start = y.q;
    let y = rk4_stages(y, st.h, &mut f);
    let (q, turned) = limit_turn(start, unit(y.q), &k.turn);
    let (l, f) = cap_step_end(q, &body.jinv, y.l, k.spin_cap);
    (Rigid { q, l, ..y }, f < 1.0 || turned > 0.0)
}

/// Scalar reference with rotation off but gravity, drag or mass ∝ area on: one RK4
/// step of `(x, u)` with vertices exactly `r_j + x` (docs/model.md §2) and
/// `u' = (s·A + g) − k_d·u`.
pub fn moving_fragment(
    bombs: &[Bomb],
    st: &StageTimes,
    rest: &[Vec3; 3],
    s: f32,
    k: &WholeForces,
    y: Motion<Vec3>,
) -> Motion<Vec3> {
    let mut f = |stage: Stage, y: Motion<Vec3>| Motion {
        x: y.u,
        u: vec3(centroid_rate(
            v3(fragment_acceleration(bombs, st.at(stage), rest, y.x)),
            v3(y.u),
            s,
            k,
        )),
    };
    rk4_stages(y, st.h, &mut f)
}
