//! The collider contact pass (docs/model.md §8). CPU twin of
//! `shaders/sim/collider_contact_count.wesl` and `collider_contact_scatter.wesl`.
//!
//! After the RK4 advance of a step from `t` to `t + h` (and the ball's pass), each
//! fragment this collider has not hit yet is tested: in the collider's frame its
//! current centroid `c = m + x` ([`crate::pose::centroid`]) moves along `o + σ·d`, `o = c − X(t)`, `d = X(t) − X(t + h)`.
//! At the first front-face entry `σ` ([`crate::collider::bvh::Bvh::first_entry`]) a bomb
//! is spawned at `c` (at `t + h`, strength from the current normal), the fragment is
//! marked hit and moved along `v` by `(1 − σ)·|v|·h`, onto the collider's surface.
//! Spawned bombs are ordered by fragment index.

use glam::Vec3;
use rayon::prelude::*;

use crate::bomb::Bomb;
use crate::collider::Collider;
use crate::fragments::{Fragments, fresh_hit_flags};
use crate::lanes::LANES;
use crate::pose::{centroid, current_normal, rest_normal, v3, vec3};
use crate::stage::StageTimes;

/// One fragment a collider entered in a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColliderHit {
    /// Fragment index.
    pub fragment: usize,
    /// Its centroid before the move: the spawned bomb's centre.
    pub centroid: Vec3,
    /// `σ` of the entry.
    pub sigma: f32,
    /// The collider triangle entered (its index in the collider mesh).
    pub triangle: u32,
}

/// What one contact pass did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PassCounts {
    /// Fragments tested (not hit before).
    pub tests: u64,
    /// BVH nodes whose box was tested, over all tests.
    pub nodes: u64,
    /// Fragments hit.
    pub hits: u64,
    /// Bombs spawned.
    pub spawned: u64,
}

/// A collider with the hit flags of its fragments (bit `lane` of `hit[block]`; padding
/// lanes count as hit).
#[derive(Clone, Debug, PartialEq)]
pub struct ColliderState {
    /// The collider.
    pub collider: Collider,
    /// Which fragments it has hit.
    pub hit: Vec<u8>,
}

impl ColliderState {
    /// `collider` with nothing hit among `fragments` fragments.
    pub fn new(collider: Collider, fragments: usize) -> Self {
        Self {
            collider,
            hit: fresh_hit_flags(fragments),
        }
    }

    /// Whether fragment `i` has been hit by this collider.
    pub fn is_hit(&self, i: usize) -> bool {
        self.hit[i / LANES] & (1 << (i % LANES)) != 0
    }

    /// Nothing hit again.
    pub fn reset(&mut self, fragments: usize) {
        self.hit = fresh_hit_flags(fragments);
    }
}

/// The contact pass of `state`'s collider over the step `st` (from `t` to `t + h`): hits
/// are moved, marked and their bombs appended to `bombs` in fragment order.
pub fn collider_contact(
    frags: &mut Fragments,
    state: &mut ColliderState,
    st: &StageTimes,
    bombs: &mut Vec<Bomb>,
) -> PassCounts {
    let collider = &state.collider;
    let h = st.h;
    let Some(sweep) = collider.sweep(st.t0, st.t1) else {
        return PassCounts::default();
    };
    let rotates = frags.rotates();
    let Fragments {
        rest,
        state: blocks,
        ..
    } = frags;
    let v = collider.velocity;
    let bvh = &collider.shape.bvh;
    let per_block: Vec<(Vec<ColliderHit>, PassCounts)> = rest
        .par_iter()
        .zip(blocks.par_iter_mut())
        .zip(state.hit.par_iter_mut())
        .enumerate()
        .map(|(bi, ((rb, sb), hb))| {
            let mut found = Vec::new();
            let mut counts = PassCounts::default();
            if *hb == u8::MAX {
                return (found, counts);
            }
            for l in 0..LANES {
                if *hb & (1 << l) != 0 {
                    continue;
                }
                let x = Vec3::new(sb.x[0][l], sb.x[1][l], sb.x[2][l]);
                let rest =
                    |j: usize| Vec3::new(rb.r[3 * j][l], rb.r[3 * j + 1][l], rb.r[3 * j + 2][l]);
                let r = [rest(0), rest(1), rest(2)].map(v3);
                let c = vec3(centroid(&r, v3(x)));
                let (entry, nodes) = bvh.first_entry(c - sweep.from, &sweep.shear);
                counts.tests += 1;
                counts.nodes += u64::from(nodes);
                let Some(entry) = entry else { continue };
                *hb |= 1 << l;
                let m = (1.0 - entry.sigma) * h;
                for k in 0..3 {
                    sb.x[k][l] += v[k] * m;
                }
                found.push(ColliderHit {
                    fragment: bi * LANES + l,
                    centroid: c,
                    sigma: entry.sigma,
                    triangle: entry.triangle,
                });
            }
            counts.hits = found.len() as u64;
            (found, counts)
        })
        .collect();
    let law = collider.spawn_law();
    let mut total = PassCounts::default();
    let before = bombs.len();
    for (hits, counts) in per_block {
        total.tests += counts.tests;
        total.nodes += counts.nodes;
        total.hits += counts.hits;
        for hit in hits {
            let rv = frags.rest_vertices(hit.fragment);
            let n = if rotates {
                current_normal(&rv, Some(frags.orientation(hit.fragment).to_array()))
            } else {
                rest_normal(&rv)
            };
            bombs.extend(law.spawned(hit.centroid, n, st.t1));
        }
    }
    total.spawned = (bombs.len() - before) as u64;
    total
}
