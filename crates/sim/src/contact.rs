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
    /// The point moved into the surface, and the impulse neither bounced it nor let it
    /// slide: where a resting rule may stop the fragment.
    pub settled: bool,
}

/// docs/model.md §5.5 at the contact point `c + r` of a fragment turning as `turning`:
/// `x += n·depth`, and where `v_n = (u + ω×r)·n < 0` the normal impulse
/// `j_n = −(1 + e)·v_n / (1 + n·((W(r×n))×r))` and the friction impulse
/// `j_t = min(μ·j_n, |v_t| / (1 + t̂·((W(r×t̂))×r)))` against the tangential velocity
/// `v_t`, applied to `u` and (with rotation, then capped) to `ℓ`.
#[expect(
    clippy::too_many_arguments,
    reason = "the contact's inputs as docs/model.md §5.5 names them"
)]
pub fn resolve_contact(
    turning: Option<Turning<'_>>,
    r: Vec3,
    n: Vec3,
    depth: f32,
    law: &ContactLaw,
    x: &mut Vec3,
    u: &mut Vec3,
    l: &mut Vec3,
) -> Resolved {
    *x += n * depth;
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
    Resolved {
        capped,
        settled: !bounces && held,
    }
}
