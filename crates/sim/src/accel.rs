//! The acceleration system of SPEC §2. CPU twin of `shaders/accel.wgsl`.
//!
//! [`bomb_acceleration`] and [`fragment_acceleration`] are the readable scalar
//! reference, written like the shader. [`ActiveBomb`] and [`accel_block`] are the fast
//! path used by [`crate::rk4_step`]: per stage the bombs that are active are found once
//! ([`active_bombs`]) with their fade and reach, and the per-fragment loop then has no
//! per-bomb branches. Both compute the same `f32` operations in the same order, so they
//! agree bit for bit (a test checks).

use glam::Vec3;

use crate::bomb::Bomb;
use crate::fragments::RestBlock;
use crate::lanes::{F8, V8};

/// `g_k(t, q)` of SPEC §2.
pub fn bomb_acceleration(bomb: &Bomb, t: f32, q: Vec3) -> Vec3 {
    let delta = t - bomb.start;
    if delta < 0.0 || delta >= bomb.duration {
        return Vec3::ZERO;
    }
    let reach = if bomb.expansion == f32::INFINITY {
        f32::INFINITY
    } else {
        delta * bomb.expansion
    };
    let diff = q - bomb.origin();
    let d = (diff.x * diff.x + diff.y * diff.y + diff.z * diff.z).sqrt();
    if d > reach || d == 0.0 {
        return Vec3::ZERO;
    }
    let fade = 1.0 - delta / bomb.duration;
    let denom = bomb.a * (d * d) + bomb.b * d + bomb.c;
    diff * (fade / (d * denom))
}

/// `A_i(t, x_i) = (1/3) Σ_j Σ_k g_k(t, r_ij + x_i)` of SPEC §2.
///
/// The sum over bombs is taken per vertex first, then the three vertex sums are
/// added: with that order two identical bombs give exactly twice the acceleration of
/// one (SPEC §3's "sum" oracle), since doubling commutes with rounding.
pub fn fragment_acceleration(bombs: &[Bomb], t: f32, rest: &[Vec3; 3], x: Vec3) -> Vec3 {
    let mut acc = Vec3::ZERO;
    for r in rest {
        let mut per_vertex = Vec3::ZERO;
        for bomb in bombs {
            per_vertex += bomb_acceleration(bomb, t, *r + x);
        }
        acc += per_vertex;
    }
    acc * (1.0 / 3.0)
}

/// A bomb that is active at one stage time, with its fade `1 − δ/ε` and reach `δ·p`
/// already computed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActiveBomb {
    /// Centre.
    pub origin: [f32; 3],
    /// `a_k`, `b_k`, `c_k`.
    pub abc: [f32; 3],
    /// `1 − δ/ε`.
    pub fade: f32,
    /// `δ·p` (or `+inf`).
    pub reach: f32,
}

/// The bombs of `bombs` that can push anything at time `t` ([`Bomb::pushing_reach`]), in
/// order.
pub fn active_bombs(bombs: &[Bomb], t: f32, out: &mut Vec<ActiveBomb>) {
    out.clear();
    for bomb in bombs {
        let Some(reach) = bomb.pushing_reach(t) else {
            continue;
        };
        let delta = t - bomb.start;
        out.push(ActiveBomb {
            origin: bomb.origin,
            abc: [bomb.a, bomb.b, bomb.c],
            fade: 1.0 - delta / bomb.duration,
            reach,
        });
    }
}

/// Acceleration of the `LANES` fragments of one block with displacement `x`, by the
/// same operations as [`fragment_acceleration`] (vertices outer, bombs inner).
#[inline(always)]
pub fn accel_block(rest: &RestBlock, x: &V8, bombs: &[ActiveBomb]) -> V8 {
    let mut acc = [F8::default(); 3];
    for j in 0..3 {
        let q = [
            F8(rest.r[3 * j]) + x[0],
            F8(rest.r[3 * j + 1]) + x[1],
            F8(rest.r[3 * j + 2]) + x[2],
        ];
        let mut per_vertex = [F8::default(); 3];
        for bomb in bombs {
            let [ox, oy, oz] = bomb.origin;
            let [a, b, c] = bomb.abc;
            let (dx, dy, dz) = (q[0] - ox, q[1] - oy, q[2] - oz);
            let d = (dx * dx + dy * dy + dz * dz).sqrt();
            let denom = (d * d) * a + d * b + c;
            // d = 0 divides by zero here; keep_where_in drops that lane.
            let w = (d * denom)
                .recip_scaled(bomb.fade)
                .keep_where_in(d, 0.0, bomb.reach);
            per_vertex[0] += dx * w;
            per_vertex[1] += dy * w;
            per_vertex[2] += dz * w;
        }
        for c in 0..3 {
            acc[c] += per_vertex[c];
        }
    }
    let third = 1.0 / 3.0;
    [acc[0] * third, acc[1] * third, acc[2] * third]
}
