//! The ground plane (docs/model.md §5.5): after the RK4 step and the ball contact, every
//! fragment with a vertex below `y = y_g` is pushed out and, when it moves into the
//! plane, given the impulse of a rigid contact with restitution and Coulomb friction
//! ([`resolve_contact`] with `n = (0, 1, 0)`).
//! CPU twin of `shaders/sim/ground_contact.wesl`.
//!
//! Per fragment and scalar ([`ground_fragment`]): contacts are rare, and the block
//! loop of [`crate::rigid_window`] first finds the lanes with a vertex below the plane
//! with the same vertex formula in SIMD, so only those lanes come here.

use glam::Vec3;
use rayon::prelude::*;

use crate::blocks::{BodyBlock, RestBlock, SpinBlock, StateBlock};
use crate::contact::{ContactLaw, resolve_contact};
use crate::fragments::Fragments;
use crate::lanes::{LANES, LaneVec3};
use crate::physics::{Ground, Physics};
use crate::pose::{Placed, vec3};

/// The ground of one step: the plane, how it answers a contact, and how close a
/// vertex must be to touch it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundStep {
    /// `y_g`.
    pub height: f32,
    /// `e`, `μ`, the bounce speed `(2·|g|)·h`, the touch distance and `ω_cap`.
    pub law: ContactLaw,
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
                    law: ContactLaw {
                        restitution,
                        friction,
                        bounce_speed,
                        touch: 2.0 * bounce_speed * h,
                        spin_cap: physics.spin_cap(h),
                    },
                }
            },
        )
    }
}

/// What the ground contact of one fragment did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Touch {
    /// A vertex was below the plane (it was pushed out).
    pub below: bool,
    /// The angular speed cap scaled `ℓ` after the impulse (docs/model.md §5.6).
    pub capped: bool,
}

/// docs/model.md §5.5 for one placed fragment: the depth of its lowest vertex below the
/// ground and the mean of the vertices that touch the plane, handed to
/// [`resolve_contact`]. `jinv` with rotation (`placed` then has `R(q̂)`).
pub fn ground_fragment(
    gs: &GroundStep,
    placed: &Placed<f32>,
    jinv: Option<&[f32; 6]>,
    x: &mut Vec3,
    u: &mut Vec3,
    l: &mut Vec3,
) -> Touch {
    let p = placed.vertices.map(vec3);
    let below = |q: &Vec3| q.y < gs.height;
    if !p.iter().any(below) {
        return Touch::default();
    }
    let depth = p
        .iter()
        .filter(|q| below(q))
        .fold(0.0f32, |d, q| d.max(gs.height - q.y));
    // The contact point is the mean of every vertex that touches the plane after the
    // push-out, not only of those that were below it.
    let (mut sum, mut count) = (Vec3::ZERO, 0u32);
    for q in &p {
        if below(q) || q.y + depth < gs.height + gs.law.touch {
            sum += *q;
            count += 1;
        }
    }
    let r = sum / count as f32 - vec3(placed.centroid);
    let done = resolve_contact(placed, jinv, r, Vec3::Y, depth, &gs.law, x, u, l);
    Touch {
        below: true,
        capped: done.capped,
    }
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
    let q = spin.as_ref().map(|sp| [0, 1, 2, 3].map(|k| sp.q[k][lane]));
    let placed = Placed::new(&rv, LaneVec3(x.to_array()), q);
    let hit = match (spin, body) {
        (Some(sp), Some(b)) => {
            let jinv = [0, 1, 2, 3, 4, 5].map(|k| b.jinv[k][lane]);
            let mut l = row3(&sp.l);
            let hit = ground_fragment(gs, &placed, Some(&jinv), &mut x, &mut u, &mut l);
            for k in 0..3 {
                sp.l[k][lane] = l[k];
            }
            if hit.capped {
                sp.capped[lane] += 1.0;
            }
            hit
        }
        _ => {
            let mut no_spin = Vec3::ZERO;
            ground_fragment(gs, &placed, None, &mut x, &mut u, &mut no_spin)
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
