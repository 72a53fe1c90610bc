//! The ground plane (docs/model.md §5.5): after the RK4 step and the ball contact, every
//! fragment with a vertex below `y = y_g` is pushed out and, when it moves into the
//! plane, given the impulse of a rigid contact with restitution and Coulomb friction.
//! CPU twin of `shaders/sim/ground_contact.wesl`.
//!
//! Per fragment and scalar ([`ground_fragment`]): contacts are rare, and the block
//! loop of [`crate::rigid_window`] first finds the lanes with a vertex below the plane
//! with the same vertex formula in SIMD, so only those lanes come here.

use glam::Vec3;
use rayon::prelude::*;

use crate::blocks::{BodyBlock, RestBlock, SpinBlock, StateBlock};
use crate::forces::vertex_mean;
use crate::fragments::Fragments;
use crate::lanes::{LANES, LaneVec3};
use crate::physics::{Ground, Physics};
use crate::pose::{Body, Pose, V3, v3, vec3, world_inverse_inertia};
use crate::spin_cap::cap_spin;

/// `|v_t|` at or below which the contact has no tangential velocity (docs/model.md §5.5).
pub const TANGENT_EPSILON: f32 = 1e-12;

/// The ground of one step: the plane and the speed `2·|g|·h` a fragment must hit it
/// with to bounce (no micro-bounces at rest).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundStep {
    /// `y_g`.
    pub height: f32,
    /// `e`.
    pub restitution: f32,
    /// `μ`.
    pub friction: f32,
    /// `(2·|g|)·h`.
    pub bounce_speed: f32,
    /// `τ = 2·((2·|g|)·h)·h`: a vertex this close above the plane touches it, and a
    /// fragment whose vertices' heights are this close lies flat (resting contact).
    pub touch: f32,
    /// `ω_cap` (docs/model.md §5.6): the impulse's new `ℓ` is capped like a step's.
    pub spin_cap: f32,
}

impl GroundStep {
    /// The ground of `physics` for steps of size `h`, if it has one.
    pub fn of(physics: &Physics, h: f32) -> Option<Self> {
        physics.ground.map(
            |Ground {
                 height,
                 restitution,
                 friction,
             }| {
                let bounce_speed = 2.0 * physics.gravity_magnitude() * h;
                Self {
                    height,
                    restitution,
                    friction,
                    bounce_speed,
                    touch: 2.0 * bounce_speed * h,
                    spin_cap: physics.spin_cap(h),
                }
            },
        )
    }
}

/// The rotation of a fragment as the contact needs it: `R(q̂)` and `J⁻¹`, for
/// `W = R J⁻¹ Rᵀ` (docs/model.md §5.5; `W = 0` without rotation).
#[derive(Clone, Copy, Debug)]
pub struct Turning<'a> {
    /// `R(q̂)`.
    pub rot: &'a [V3<f32>; 3],
    /// `J⁻¹`.
    pub jinv: &'a [f32; 6],
}

/// What the ground contact of one fragment did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Touch {
    /// A vertex was below the plane (it was pushed out).
    pub below: bool,
    /// The angular speed cap scaled `ℓ` after the impulse (docs/model.md §5.6).
    pub capped: bool,
}

/// docs/model.md §5.5 for one fragment with current vertices `p` and centroid `c`: pushes `x`
/// out of the ground and applies the contact impulse to `u` (and `ℓ` when `turning`,
/// then capped by docs/model.md §5.6 before the resting rule looks at it).
pub fn ground_fragment(
    gs: &GroundStep,
    p: &[Vec3; 3],
    c: Vec3,
    turning: Option<Turning<'_>>,
    x: &mut Vec3,
    u: &mut Vec3,
    l: &mut Vec3,
) -> Touch {
    let below = |q: &Vec3| q.y < gs.height;
    if !p.iter().any(below) {
        return Touch::default();
    }
    let mut capped = false;
    let depth = p
        .iter()
        .filter(|q| below(q))
        .fold(0.0f32, |d, q| d.max(gs.height - q.y));
    x.y += depth;
    // The contact point is the mean of every vertex that touches the plane after the
    // push-out, not only of those that were below it.
    let (mut sum, mut count) = (Vec3::ZERO, 0u32);
    for q in p {
        if below(q) || q.y + depth < gs.height + gs.touch {
            sum += *q;
            count += 1;
        }
    }
    let r = sum / count as f32 - c;
    let w = |v: Vec3| match turning {
        Some(t) => vec3(world_inverse_inertia(t.rot, t.jinv, LaneVec3(v.to_array()))),
        None => Vec3::ZERO,
    };
    let n = Vec3::Y;
    let vp = *u + w(*l).cross(r);
    let vn = vp.dot(n);
    if vn < 0.0 {
        let bounces = -vn > gs.bounce_speed;
        let e = if bounces { gs.restitution } else { 0.0 };
        let jn = -(1.0 + e) * vn / (1.0 + n.dot(w(r.cross(n)).cross(r)));
        let vt = vp - n * vn;
        let speed = vt.length();
        let (jt, t, held) = if speed <= TANGENT_EPSILON {
            (0.0, Vec3::ZERO, true)
        } else {
            let t = vt / speed;
            let stick = speed / (1.0 + t.dot(w(r.cross(t)).cross(r)));
            let limit = gs.friction * jn;
            (limit.min(stick), t, stick <= limit)
        };
        let delta = n * jn - t * jt;
        *u += delta;
        if let Some(t) = turning {
            let (lc, f) = cap_spin(t.rot, t.jinv, v3(*l + r.cross(delta)), gs.spin_cap);
            *l = vec3(lc);
            capped = f < 1.0;
        }
        if !bounces && held && rests(gs, p, c, *u, w(*l)) {
            *u = Vec3::ZERO;
            *l = Vec3::ZERO;
        }
    }
    Touch {
        below: true,
        capped,
    }
}

/// The resting rule (beyond docs/model.md §5.5's formulas, see ARCHITECTURE.md): after a contact
/// that neither bounced nor slid, a fragment that lies flat (its vertices' heights
/// within `touch`) and whose every vertex moves slower than `bounce_speed` stops.
/// Without it, and without touching vertices in the contact point, a fragment rocks
/// on alternating vertices for ever, the push-out feeding it about `g·d` a step.
fn rests(gs: &GroundStep, p: &[Vec3; 3], c: Vec3, u: Vec3, omega: Vec3) -> bool {
    let (low, high) = p
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), q| {
            (lo.min(q.y), hi.max(q.y))
        });
    let slow = |q: &Vec3| (u + omega.cross(*q - c)).length() <= gs.bounce_speed;
    high - low <= gs.touch && p.iter().all(slow)
}

/// [`ground_fragment`] for lane `lane` of a block, reading and writing the block's
/// rows (the cap count too); `spin` and `body` with rotation on. The vertices are
/// computed as the SIMD body computes them (the same generic [`Pose`], or `r_j + x`
/// without rotation).
pub fn ground_lane(
    gs: &GroundStep,
    rest: &RestBlock,
    body: Option<&BodyBlock>,
    state: &mut StateBlock,
    spin: Option<&mut SpinBlock>,
    lane: usize,
) -> Touch {
    let r = &rest.r;
    let vertex = |j: usize| LaneVec3([r[3 * j][lane], r[3 * j + 1][lane], r[3 * j + 2][lane]]);
    let rv = [vertex(0), vertex(1), vertex(2)];
    let row3 = |rows: &[[f32; LANES]; 3]| Vec3::new(rows[0][lane], rows[1][lane], rows[2][lane]);
    let (mut x, mut u) = (row3(&state.x), row3(&state.u));
    let hit = match (spin, body) {
        (Some(sp), Some(b)) => {
            let jinv = [0, 1, 2, 3, 4, 5].map(|k| b.jinv[k][lane]);
            let q = [0, 1, 2, 3].map(|k| sp.q[k][lane]);
            let fb = Body::new(&rv, b.s[lane], jinv);
            let pose = Pose::new(&fb, LaneVec3(x.to_array()), q);
            let turning = Turning {
                rot: &pose.rot,
                jinv: &fb.jinv,
            };
            let mut l = row3(&sp.l);
            let p = pose.vertices().map(vec3);
            let hit = ground_fragment(gs, &p, vec3(pose.c), Some(turning), &mut x, &mut u, &mut l);
            for k in 0..3 {
                sp.l[k][lane] = l[k];
            }
            if hit.capped {
                sp.capped[lane] += 1.0;
            }
            hit
        }
        _ => {
            let xv = LaneVec3(x.to_array());
            let p = [rv[0] + xv, rv[1] + xv, rv[2] + xv].map(vec3);
            let c = vec3(vertex_mean(rv) + xv);
            let mut no_spin = Vec3::ZERO;
            ground_fragment(gs, &p, c, None, &mut x, &mut u, &mut no_spin)
        }
    };
    for k in 0..3 {
        state.x[k][lane] = x[k];
        state.u[k][lane] = u[k];
    }
    hit
}

/// [`ground_lane`] for the lanes of one block whose bit is set in `lanes`.
pub fn ground_block(
    gs: &GroundStep,
    rest: &RestBlock,
    body: Option<&BodyBlock>,
    state: &mut StateBlock,
    mut spin: Option<&mut SpinBlock>,
    lanes: u8,
) {
    for lane in 0..LANES {
        if lanes & (1 << lane) != 0 {
            ground_lane(gs, rest, body, state, spin.as_deref_mut(), lane);
        }
    }
}

/// The ground contact pass of one step over every fragment, block by block in
/// parallel (used after a ball contact pass; without a ball it runs inside the block
/// loop of [`crate::rigid_window`]).
pub fn ground_contact(frags: &mut Fragments, gs: &GroundStep) {
    let Fragments {
        rest,
        state,
        spin,
        body,
        ..
    } = frags;
    if spin.is_empty() {
        rest.par_iter()
            .zip(state.par_iter_mut())
            .for_each(|(r, s)| ground_block(gs, r, None, s, None, u8::MAX));
    } else {
        rest.par_iter()
            .zip(body.par_iter())
            .zip(state.par_iter_mut())
            .zip(spin.par_iter_mut())
            .for_each(|(((r, b), s), sp)| ground_block(gs, r, Some(b), s, Some(sp), u8::MAX));
    }
}
