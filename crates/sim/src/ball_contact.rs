//! Collision via explosion (docs/model.md §4). CPU twin of `shaders/sim/ball_contact_count.wesl`
//! and `ball_contact_scatter.wesl`.
//!
//! After the RK4 advance of a step from `t` to `t + h`, the ball is placed at
//! `C(t + h)` and every fragment not yet hit is tested: `Q` is the point of the
//! fragment's current triangle closest to `C`. On contact (`|Q − C| < R`) a bomb is
//! spawned at `Q`, the fragment is marked as hit and pushed out of the ball along its
//! normal. Spawned bombs are ordered by fragment index.

use glam::Vec3;
use rayon::prelude::*;

use crate::blocks::SpinBlock;
use crate::bomb::{Bomb, SpawnLaw};
use crate::fragments::Fragments;
use crate::geometry::closest_point_on_triangle;
use crate::lanes::LANES;
use crate::pose::{current_normal, current_vertices, rest_normal};

/// A ball moving at constant velocity (docs/model.md §4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ball {
    /// Centre `C_0` at time `t_0`.
    pub position: Vec3,
    /// Constant velocity `v`.
    pub velocity: Vec3,
    /// Radius `R > 0`.
    pub radius: f32,
    /// Time `t_0` from which the ball exists.
    pub start: f32,
    /// Exponent `k` of `|v̂·n̂|^k`.
    pub k: f32,
    /// Duration `ε_c` of the spawned bombs.
    pub duration: f32,
    /// Base attenuation `a_0, b_0, c_0`.
    pub abc: [f32; 3],
    /// Base expansion `p_0`.
    pub expansion: f32,
}

impl Ball {
    /// Centre `C(t) = C_0 + v·(t − t_0)`, or `None` before `t_0`.
    pub fn centre(&self, t: f32) -> Option<Vec3> {
        (t >= self.start).then(|| self.position + self.velocity * (t - self.start))
    }

    /// How its contacts spawn bombs.
    pub fn spawn_law(&self) -> SpawnLaw {
        SpawnLaw {
            velocity: self.velocity,
            k: self.k,
            duration: self.duration,
            abc: self.abc,
            expansion: self.expansion,
        }
    }

    /// [`SpawnLaw::strength`] of this ball.
    pub fn spawn_strength(&self, n: Vec3) -> Option<f32> {
        self.spawn_law().strength(n)
    }

    /// The bomb a contact at `q` with a fragment of normal `n` spawns at time `t`, or
    /// `None` when it spawns none ([`SpawnLaw::spawned`]).
    pub fn spawned_bomb(&self, q: Vec3, n: Vec3, t: f32) -> Option<Bomb> {
        self.spawn_law().spawned(q, n, t)
    }
}

/// The result of testing one fragment against the ball.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Fragment index.
    pub fragment: usize,
    /// The closest point `Q` before the push.
    pub point: Vec3,
    /// How far the fragment moves along its normal (signed).
    pub push: f32,
}

/// Tests one fragment (current vertices `tri`, unit normal `n`) against a ball at `c`
/// of radius `r` moving with `v`. On contact returns `Q` and the signed push `m` along
/// `n` that makes the distance of `C` from the plane `sqrt(R² − e²)`.
pub fn contact(tri: &[Vec3; 3], n: Vec3, c: Vec3, r: f32, v: Vec3) -> Option<(Vec3, f32)> {
    let (q, _, e) = closest_point_on_triangle(c, tri, n);
    if (q - c).length() >= r {
        return None;
    }
    let h0 = (c - tri[0]).dot(n);
    // The side of the plane the ball is on; on the plane itself, the ball pushes the
    // fragment the way it is moving.
    let side = if h0 > 0.0 {
        1.0
    } else if h0 < 0.0 || v.dot(n) >= 0.0 {
        -1.0
    } else {
        1.0
    };
    let s = (r * r - e * e).max(0.0).sqrt();
    Some((q, h0 - side * s))
}

/// The contact pass of one step: the ball at `C(t1)`; contacts are pushed out, marked
/// hit and their bombs appended to `bombs` in fragment order. Returns how many bombs
/// were spawned.
pub fn ball_contact(frags: &mut Fragments, ball: &Ball, t1: f32, bombs: &mut Vec<Bomb>) -> usize {
    let Some(c) = ball.centre(t1) else { return 0 };
    let len = frags.len();
    let rotates = frags.rotates();
    let Fragments {
        rest,
        state,
        hit,
        spin,
        ..
    } = frags;
    let spin: &[SpinBlock] = spin;
    let per_block: Vec<Vec<Contact>> = rest
        .par_iter()
        .zip(state.par_iter_mut())
        .zip(hit.par_iter_mut())
        .enumerate()
        .map(|(bi, ((rb, sb), hb))| {
            let mut found = Vec::new();
            if *hb == u8::MAX {
                return found;
            }
            for l in 0..LANES {
                if *hb & (1 << l) != 0 {
                    continue;
                }
                let i = bi * LANES + l;
                debug_assert!(i < len, "padding lanes are flagged as hit");
                let x = Vec3::new(sb.x[0][l], sb.x[1][l], sb.x[2][l]);
                // Written out, not `array::map`: this loop is hot and the map is not
                // reliably inlined.
                let rest =
                    |j: usize| Vec3::new(rb.r[3 * j][l], rb.r[3 * j + 1][l], rb.r[3 * j + 2][l]);
                let r = [rest(0), rest(1), rest(2)];
                let (tri, n) = if rotates {
                    // docs/model.md §4 on the current rotated triangle and normal.
                    let q = spin[bi].q;
                    let q = Some([q[0][l], q[1][l], q[2][l], q[3][l]]);
                    (current_vertices(&r, x, q), current_normal(&r, q))
                } else {
                    let n = rest_normal(&r);
                    ([r[0] + x, r[1] + x, r[2] + x], n)
                };
                if let Some((q, push)) = contact(&tri, n, c, ball.radius, ball.velocity) {
                    *hb |= 1 << l;
                    for k in 0..3 {
                        sb.x[k][l] += n[k] * push;
                    }
                    found.push(Contact {
                        fragment: i,
                        point: q,
                        push,
                    });
                }
            }
            found
        })
        .collect();
    let before = bombs.len();
    for contact in per_block.into_iter().flatten() {
        let n = frags.normal(contact.fragment);
        if let Some(b) = ball.spawned_bomb(contact.point, n, t1) {
            bombs.push(b);
        }
    }
    bombs.len() - before
}
