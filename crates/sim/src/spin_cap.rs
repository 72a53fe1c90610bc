//! The angular speed cap and the turn limit of docs/model.md §5.6, generic over
//! [`Real`] (the scalar reference and the SIMD bodies are one code):
//!
//! ```text
//! ω = R(q)·(J⁻¹·(R(q)ᵀ·ℓ)),  f = min(ω_cap / √(ω·ω), 1) where ω·ω > ω_cap², else 1,  ℓ ← ℓ·f
//! ```
//!
//! CPU twin of `cap_spin`, `cap_factor` and `limit_turn` in `shaders/shared/pose.wesl`.

use crate::lanes::Real;
use crate::physics::Physics;
use crate::pose::{V3, rotation, world_inverse_inertia};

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
