//! The response of a rigid fragment to a contact (docs/model.md §5.5), written once for
//! any surface: the fragment touches it at `c + r`, `depth` deep along the unit normal
//! `n`; it is pushed out along `n` and, where that point moves into the surface, given
//! the impulse of a rigid contact with restitution and Coulomb friction. The ground
//! ([`crate::ground_contact`]) is the surface `n = (0, 1, 0)`. CPU twin of
//! `shaders/shared/contact.wesl`.

use glam::Vec3;

use crate::pose::{Placed, V3, v3, vec3, world_inverse_inertia};
use crate::spin_cap::cap_spin;

/// `|v_t|` at or below which the contact has no tangential velocity (docs/model.md §5.5).
pub const TANGENT_EPSILON: f32 = 1e-12;

/// How a surface answers a contact in one step (docs/model.md §5.5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLaw {
    /// `e ∈ [0, 1]`.
    pub restitution: f32,
    /// `μ ≥ 0`.
    pub friction: f32,
    /// `(2·|g|)·h`: a contact point must move into the surface faster than this to
    /// bounce (no micro-bounces at rest).
    pub bounce_speed: f32,
    /// `τ = 2·((2·|g|)·h)·h`: a vertex this close to the surface touches it, and a
    /// fragment whose vertices' heights along `n` are this close lies flat.
    pub touch: f32,
    /// `ω_cap` (docs/model.md §5.6): the impulse's new `ℓ` is capped like a step's.
    pub spin_cap: f32,
}

/// The rotation of a fragment as the contact needs it: `R(q̂)` and `J⁻¹`, for
/// `W = R J⁻¹ Rᵀ` (`W = 0` without rotation).
#[derive(Clone, Copy, Debug)]
pub struct Turning<'a> {
    /// `R(q̂)`.
    pub rot: &'a [V3<f32>; 3],
    /// `J⁻¹`.
    pub jinv: &'a [f32; 6],
}

impl<'a> Turning<'a> {
    /// The rotation of `placed` with inverse inertia `jinv`; `None` without rotation.
    pub fn of(placed: &'a Placed<f32>, jinv: Option<&'a [f32; 6]>) -> Option<Self> {
        let rot = placed.rot.as_ref()?;
        Some(Self { rot, jinv: jinv? })
    }

    /// `W·v` (zero without rotation).
    pub fn apply(turning: Option<Self>, v: Vec3) -> Vec3 {
        match turning {
            Some(t) => vec3(world_inverse_inertia(t.rot, t.jinv, v3(v))),
            None => Vec3::ZERO,
        }
    }
}

/// What one contact resolution did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Resolved {
    /// The angular speed cap scaled `ℓ` after the impulse.
    pub capped: bool,
    /// The resting rule stopped the fragment.
    pub rested: bool,
}

/// docs/model.md §5.5 for `placed` (`jinv` with rotation) touching a surface at `c + r`,
/// `depth` deep along the unit normal `n`: `x += n·depth`, and where
/// `v_n = (u + ω×r)·n < 0` the normal impulse `j_n = −(1 + e)·v_n / (1 + n·((W(r×n))×r))`
/// and the friction impulse `j_t = min(μ·j_n, |v_t| / (1 + t̂·((W(r×t̂))×r)))` against
/// the tangential velocity `v_t`, applied to `u` and (with rotation, then capped) to
/// `ℓ`; then the resting rule ([`rests`]).
#[expect(
    clippy::too_many_arguments,
    reason = "the contact's inputs as docs/model.md §5.5 names them"
)]
pub fn resolve_contact(
    placed: &Placed<f32>,
    jinv: Option<&[f32; 6]>,
    r: Vec3,
    n: Vec3,
    depth: f32,
    law: &ContactLaw,
    x: &mut Vec3,
    u: &mut Vec3,
    l: &mut Vec3,
) -> Resolved {
    *x += n * depth;
    let turning = Turning::of(placed, jinv);
    let w = |v: Vec3| Turning::apply(turning, v);
    let vp = *u + w(*l).cross(r);
    let vn = vp.dot(n);
    if vn >= 0.0 || vn.is_nan() {
        return Resolved::default();
    }
    let bounces = -vn > law.bounce_speed;
    let e = if bounces { law.restitution } else { 0.0 };
    let jn = -(1.0 + e) * vn / (1.0 + n.dot(w(r.cross(n)).cross(r)));
    let vt = vp - n * vn;
    let speed = vt.length();
    let (jt, t, held) = if speed <= TANGENT_EPSILON {
        (0.0, Vec3::ZERO, true)
    } else {
        let t = vt / speed;
        let stick = speed / (1.0 + t.dot(w(r.cross(t)).cross(r)));
        let limit = law.friction * jn;
        (limit.min(stick), t, stick <= limit)
    };
    let delta = n * jn - t * jt;
    *u += delta;
    let mut capped = false;
    if let Some(t) = turning {
        let (lc, f) = cap_spin(t.rot, t.jinv, v3(*l + r.cross(delta)), law.spin_cap);
        *l = vec3(lc);
        capped = f < 1.0;
    }
    let rested = !bounces && held && rests(law, placed, n, *u, w(*l));
    if rested {
        *u = Vec3::ZERO;
        *l = Vec3::ZERO;
    }
    Resolved { capped, rested }
}

/// The resting rule (beyond docs/model.md §5.5's formulas, docs/decisions.md): after a
/// contact that neither bounced nor slid, a fragment that lies flat (its vertices'
/// heights along `n`, before the push-out, within `touch`) and whose every vertex moves
/// slower than `bounce_speed` stops. Without it, and without touching vertices in the
/// contact point, a fragment rocks on alternating vertices for ever, the push-out feeding
/// it about `g·d` a step.
pub fn rests(law: &ContactLaw, placed: &Placed<f32>, n: Vec3, u: Vec3, omega: Vec3) -> bool {
    let p = placed.vertices.map(vec3);
    let c = vec3(placed.centroid);
    let (low, high) = p
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), q| {
            let h = q.dot(n);
            (lo.min(h), hi.max(h))
        });
    let slow = |q: &Vec3| (u + omega.cross(*q - c)).length() <= law.bounce_speed;
    high - low <= law.touch && p.iter().all(slow)
}
