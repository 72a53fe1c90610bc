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
use crate::fragments::{LANES, RestBlock};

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

/// The bombs of `bombs` that can push anything at time `t`, in order. A bomb whose
/// reach is still 0 is left out too: it pushes nothing (`d > 0 = reach` or `d = 0`).
pub fn active_bombs(bombs: &[Bomb], t: f32, out: &mut Vec<ActiveBomb>) {
    out.clear();
    for bomb in bombs {
        let delta = t - bomb.start;
        let Some(reach) = bomb.reach(t) else { continue };
        if reach == 0.0 {
            continue;
        }
        out.push(ActiveBomb {
            origin: bomb.origin,
            abc: [bomb.a, bomb.b, bomb.c],
            fade: 1.0 - delta / bomb.duration,
            reach,
        });
    }
}

/// One row of `LANES` values.
pub type Row = [f32; LANES];

/// Acceleration of the `LANES` fragments of one block with displacement `x`, by the
/// same operations as [`fragment_acceleration`] (vertices outer, bombs inner).
#[inline(always)]
pub fn accel_block(rest: &RestBlock, x: &[Row; 3], bombs: &[ActiveBomb]) -> [Row; 3] {
    let mut acc = [[0.0f32; LANES]; 3];
    for j in 0..3 {
        let mut q = [[0.0f32; LANES]; 3];
        for c in 0..3 {
            for l in 0..LANES {
                q[c][l] = rest.r[3 * j + c][l] + x[c][l];
            }
        }
        let mut per_vertex = [[0.0f32; LANES]; 3];
        for bomb in bombs {
            let [ox, oy, oz] = bomb.origin;
            let [a, b, c] = bomb.abc;
            for l in 0..LANES {
                let dx = q[0][l] - ox;
                let dy = q[1][l] - oy;
                let dz = q[2][l] - oz;
                let d = (dx * dx + dy * dy + dz * dz).sqrt();
                let denom = a * (d * d) + b * d + c;
                let w = bomb.fade / (d * denom);
                // A select, not a branch: both sides are computed for every lane.
                let w = if d > bomb.reach || d == 0.0 { 0.0 } else { w };
                per_vertex[0][l] += dx * w;
                per_vertex[1][l] += dy * w;
                per_vertex[2][l] += dz * w;
            }
        }
        for c in 0..3 {
            for l in 0..LANES {
                acc[c][l] += per_vertex[c][l];
            }
        }
    }
    for row in &mut acc {
        for v in row.iter_mut() {
            *v *= 1.0 / 3.0;
        }
    }
    acc
}
