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
use crate::rk4_step::{Motion, rk4_stages};
use crate::window_plan::{Stage, StageTimes};

/// A 3-vector over [`Real`]: glam's `Vec3` for `f32`, three lane rows for SIMD.
pub type V3<R> = LaneVec3<R>;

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

/// The turn limit of one step (docs/model.md §5.6): the cosine and sine of half of
/// `ω_cap·h`, the largest angle a step may turn a fragment by; computed once in f64 on
/// the host and given to both engines.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TurnLimit {
    /// `cos(ω_cap·h/2)`.
    pub cos: f32,
    /// `sin(ω_cap·h/2)`.
    pub sin: f32,
}

impl TurnLimit {
    /// The limit of `physics` for steps of size `h`. `cos` is at most `1 − 2⁻²¹` (a turn of
    /// about 2.8e-3 rad): closer to 1, the rounding of a unit quaternion alone would read
    /// as a turn, and a fragment at rest would be "limited" every step.
    pub fn of(p: &Physics, h: f32) -> Self {
        let half = 0.5 * f64::from(p.spin_cap(h)) * f64::from(h);
        let cos = half.cos().min(1.0 - f64::from(2.0f32.powi(-21)));
        Self {
            cos: cos as f32,
            sin: (1.0 - cos * cos).sqrt() as f32,
        }
    }
}

/// The per-fragment constants the rigid derivative reads: rest centroid `m`, body
/// offsets `ρ_j`, mass scale `s` and `J⁻¹` (`xx, yy, zz, xy, xz, yz`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body<R> {
    /// `m = ((r0 + r1) + r2)·(1/3)`.
    pub m: V3<R>,
    /// `ρ_j = r_j − m`.
    pub rho: [V3<R>; 3],
    /// `s_i`.
    pub s: R,
    /// `J_i⁻¹`.
    pub jinv: [R; 6],
}

impl<R: Real> Body<R> {
    /// The constants of a fragment with rest vertices `r`.
    #[inline(always)]
    pub fn new(r: &[V3<R>; 3], s: R, jinv: [R; 6]) -> Self {
        let m = vertex_mean(*r);
        Self {
            m,
            rho: [r[0] - m, r[1] - m, r[2] - m],
            s,
            jinv,
        }
    }
}

/// `q̂ = q·(1/|q|)` with `|q|² = ((x² + y²) + z²) + w²`; also the renormalisation
/// after each step.
#[inline(always)]
pub fn unit<R: Real>(q: [R; 4]) -> [R; 4] {
    let [x, y, z, w] = q;
    let inv = R::splat(1.0) / (x * x + y * y + z * z + w * w).sqrt();
    [x * inv, y * inv, z * inv, w * inv]
}

/// `R(q̂)`, rows first, for a unit quaternion `(x, y, z, w)`.
#[inline(always)]
pub fn rotation<R: Real>(q: [R; 4]) -> [V3<R>; 3] {
    let [x, y, z, w] = q;
    let (one, two) = (R::splat(1.0), R::splat(2.0));
    [
        LaneVec3([
            one - two * (y * y + z * z),
            two * (x * y - z * w),
            two * (x * z + y * w),
        ]),
        LaneVec3([
            two * (x * y + z * w),
            one - two * (x * x + z * z),
            two * (y * z - x * w),
        ]),
        LaneVec3([
            two * (x * z - y * w),
            two * (y * z + x * w),
            one - two * (x * x + y * y),
        ]),
    ]
}

/// `M·v`, each component `(M_a0·v0 + M_a1·v1) + M_a2·v2`.
#[inline(always)]
pub fn mat_vec<R: Real>(m: &[V3<R>; 3], v: V3<R>) -> V3<R> {
    LaneVec3([m[0].dot(v), m[1].dot(v), m[2].dot(v)])
}

/// `Mᵀ·v`, each component `(M_0a·v0 + M_1a·v1) + M_2a·v2`.
#[inline(always)]
pub fn mat_t_vec<R: Real>(m: &[V3<R>; 3], v: V3<R>) -> V3<R> {
    let [a, b, c] = v.0;
    (m[0].scale(a) + m[1].scale(b)) + m[2].scale(c)
}

/// `W·v = R·(J⁻¹·(Rᵀ·v))`, the world inverse inertia applied to `v` (`ω = W·ℓ`).
#[inline(always)]
pub fn world_inverse_inertia<R: Real>(rot: &[V3<R>; 3], jinv: &[R; 6], v: V3<R>) -> V3<R> {
    let [b0, b1, b2] = mat_t_vec(rot, v).0;
    let [xx, yy, zz, xy, xz, yz] = *jinv;
    let jb = LaneVec3([
        xx * b0 + xy * b1 + xz * b2,
        xy * b0 + yy * b1 + yz * b2,
        xz * b0 + yz * b1 + zz * b2,
    ]);
    mat_vec(rot, jb)
}

/// The angular speed cap of docs/model.md §5.6 on `ℓ` of a fragment with rotation `rot`
/// and `J⁻¹` `jinv`: `ℓ·f` with `f` = [`cap_factor`] of `ω = W ℓ`. Returns `(ℓ·f, f)`;
/// `f < 1` where it capped, and where `f = 1` `ℓ` keeps its bits.
#[inline(always)]
pub fn cap_spin<R: Real>(rot: &[V3<R>; 3], jinv: &[R; 6], l: V3<R>, cap: f32) -> (V3<R>, R) {
    let f = cap_factor(world_inverse_inertia(rot, jinv, l), cap);
    (l.scale(f), f)
}

/// `f = min(cap/|ω|, 1)` where `|ω|² > cap²`, else exactly 1 (also at rest, so no
/// division by 0, which a GPU need not compute as IEEE does). Skips the square root and
/// the division when no lane is above the cap.
#[inline(always)]
pub fn cap_factor<R: Real>(omega: V3<R>, cap: f32) -> R {
    let (w2, c2, one) = (omega.dot(omega), cap * cap, R::splat(1.0));
    if !w2.any_above(c2) {
        return one;
    }
    w2.select_above(c2, (R::splat(cap) / w2.sqrt()).min(one), one)
}

/// Whether `|W ℓ|` may exceed `cap` for some lane: `|W ℓ| ≤ λ_max(J⁻¹)·|ℓ| ≤ tr(J⁻¹)·|ℓ|`
/// (`J⁻¹` is positive semi-definite), with a margin of 1e-3 far above the rounding of
/// `W ℓ`. Where it says no, [`cap_spin`] would give `f = 1`: the caller may skip it.
#[inline(always)]
pub fn may_exceed_cap<R: Real>(jinv: &[R; 6], l: V3<R>, cap: f32) -> bool {
    let trace = jinv[0] + jinv[1] + jinv[2];
    (trace * trace * l.dot(l)).any_above(cap * cap * (1.0 - 1e-3))
}

/// The cap at a step's end (docs/model.md §5.6): `ℓ` capped with `W` of the step's final
/// `q` (renormalised, then turn-limited), or `(ℓ, 1)` unchanged where no lane can be
/// above the cap.
#[inline(always)]
pub fn cap_step_end<R: Real>(q: [R; 4], jinv: &[R; 6], l: V3<R>, cap: f32) -> (V3<R>, R) {
    if may_exceed_cap(jinv, l, cap) {
        cap_spin(&rotation(q), jinv, l, cap)
    } else {
        (l, R::splat(1.0))
    }
}

/// `((a.x·b.x + a.y·b.y) + a.z·b.z) + a.w·b.w`.
#[inline(always)]
fn dot4<R: Real>(a: [R; 4], b: [R; 4]) -> R {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
}

/// The step's turn limit (docs/model.md §5.6) on the unit orientation `to` a step
/// reached from the unit `from`: where they are further apart than `2·acos(lim.cos)`
/// (`|from·to| < lim.cos`), the orientation that far from `from` towards `to`,
/// `from·cos + r̂·sin` with `r = ±to − |c|·from`; elsewhere `to` with its bits. Returns
/// the orientation and 1 where it limited (else 0). Slivers need it: `ℓ` capped at each
/// step's end does not bound how far RK4's stages turn a very stiff body in between.
#[inline(always)]
pub fn limit_turn<R: Real>(from: [R; 4], to: [R; 4], lim: &TurnLimit) -> ([R; 4], R) {
    let (zero, one) = (R::splat(0.0), R::splat(1.0));
    let c = dot4(from, to);
    // `−|c|`: above `−cos` where the step turned further than the limit.
    let far = zero - c.max(zero - c);
    if !far.any_above(-lim.cos) {
        return (to, zero);
    }
    let sign = c.select_above(0.0, one, zero - one);
    // No closures here: one would be compiled outside the SIMD dispatch, without its
    // target features (crate::lanes).
    let cs = c * sign;
    let r = [
        to[0] * sign - from[0] * cs,
        to[1] * sign - from[1] * cs,
        to[2] * sign - from[2] * cs,
        to[3] * sign - from[3] * cs,
    ];
    let inv = one / dot4(r, r).sqrt();
    let (cos, sin) = (R::splat(lim.cos), R::splat(lim.sin));
    let q = [
        far.select_above(-lim.cos, from[0] * cos + (r[0] * inv) * sin, to[0]),
        far.select_above(-lim.cos, from[1] * cos + (r[1] * inv) * sin, to[1]),
        far.select_above(-lim.cos, from[2] * cos + (r[2] * inv) * sin, to[2]),
        far.select_above(-lim.cos, from[3] * cos + (r[3] * inv) * sin, to[3]),
    ];
    (q, far.select_above(-lim.cos, one, zero))
}

/// Where a rigid fragment is: `q̂`, `R(q̂)`, the centroid `c = m + x` and the body
/// offsets in the world `d_j = R ρ_j` (vertices `p_j = c + d_j`).
#[derive(Clone, Copy, Debug)]
pub struct Pose<R> {
    /// `q̂`.
    pub qhat: [R; 4],
    /// `R(q̂)`.
    pub rot: [V3<R>; 3],
    /// `c`.
    pub c: V3<R>,
    /// `d_j`.
    pub d: [V3<R>; 3],
}

impl<R: Real> Pose<R> {
    /// The pose of a fragment with constants `body`, displacement `x`, orientation `q`.
    #[inline(always)]
    pub fn new(body: &Body<R>, x: V3<R>, q: [R; 4]) -> Self {
        let qhat = unit(q);
        let rot = rotation(qhat);
        let d = [
            mat_vec(&rot, body.rho[0]),
            mat_vec(&rot, body.rho[1]),
            mat_vec(&rot, body.rho[2]),
        ];
        Self {
            qhat,
            rot,
            c: body.m + x,
            d,
        }
    }

    /// The current vertices `p_j = c + d_j`.
    #[inline(always)]
    pub fn vertices(&self) -> [V3<R>; 3] {
        [self.c + self.d[0], self.c + self.d[1], self.c + self.d[2]]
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

/// glam's vector as a [`V3<f32>`].
pub fn v3(v: Vec3) -> V3<f32> {
    LaneVec3(v.to_array())
}

/// A [`V3<f32>`] as glam's vector.
pub fn vec3(v: V3<f32>) -> Vec3 {
    Vec3::from_array(v.0)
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

/// The current vertices of a fragment with rest vertices `rest` and displacement `x`:
/// `r_j + x` without rotation (exactly docs/model.md §2), `c + R(q̂)ρ_j` with orientation `q`.
pub fn current_vertices(rest: &[Vec3; 3], x: Vec3, q: Option<[f32; 4]>) -> [Vec3; 3] {
    match q {
        None => [rest[0] + x, rest[1] + x, rest[2] + x],
        Some(q) => {
            let body = Body::new(&rest.map(v3), 1.0, [0.0; 6]);
            Pose::new(&body, v3(x), q).vertices().map(vec3)
        }
    }
}

/// The current unit normal: the rest normal `normalize((r1 − r0) × (r2 − r0))`, turned
/// by `R(q̂)` and normalised again with orientation `q` (docs/model.md §4 on rotated fragments).
pub fn current_normal(rest: &[Vec3; 3], q: Option<[f32; 4]>) -> Vec3 {
    let n = (rest[1] - rest[0])
        .cross(rest[2] - rest[0])
        .normalize_or_zero();
    match q {
        None => n,
        Some(q) => vec3(mat_vec(&rotation(unit(q)), v3(n))).normalize_or_zero(),
    }
}
