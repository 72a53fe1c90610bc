//! The force seam: the per-vertex bomb sums `G_ij = Σ_k g_k(t, q_ij)` of docs/model.md §2 at
//! three given vertex positions, and how the integrators compose them into the
//! fragment's acceleration `A_i = (1/3) Σ_j G_ij`. CPU twin of the shared WGSL bomb
//! module (`g_k` and the per-vertex sums) in `shaders/`.
//!
//! [`bomb_acceleration`] and [`bomb_sums`] are the readable scalar reference, written
//! like docs/model.md §2. [`bomb_sums_block`] is the same for the [`LANES`] fragments of a
//! block, generic over [`Lanes`]: the one SIMD body of `g_k`, run with AVX2 or the
//! portable lanes, over the bombs of one stage found beforehand
//! ([`crate::window_plan`]), with no per-bomb branches. Both compute the same `f32`
//! operations in the same order, so they agree bit for bit (tests check).
//!
//! [`LANES`]: crate::lanes::LANES

use std::ops::{Add, Mul};

use glam::Vec3;

use crate::blocks::RestBlock;
use crate::bomb::{ActiveBomb, Bomb, Envelope};
use crate::lanes::{LaneVec3, Lanes};

/// `g_k(t, q)` of docs/model.md §2.
pub fn bomb_acceleration(bomb: &Bomb, t: f32, q: Vec3) -> Vec3 {
    let Some(Envelope { fade, reach }) = bomb.envelope(t) else {
        return Vec3::ZERO;
    };
    let diff = q - bomb.origin();
    let d = (diff.x * diff.x + diff.y * diff.y + diff.z * diff.z).sqrt();
    if d > reach || d == 0.0 {
        return Vec3::ZERO;
    }
    let denom = bomb.a * (d * d) + bomb.b * d + bomb.c;
    diff * (fade / (d * denom))
}

/// `G_ij = Σ_k g_k(t, q_ij)` at the three vertices `q`, each summed over `bombs` in
/// order starting from zero.
pub fn bomb_sums(bombs: &[Bomb], t: f32, q: &[Vec3; 3]) -> [Vec3; 3] {
    q.map(|q| {
        let mut g = Vec3::ZERO;
        for bomb in bombs {
            g += bomb_acceleration(bomb, t, q);
        }
        g
    })
}

/// [`bomb_sums`] for the [`crate::lanes::LANES`] fragments of a block, over the
/// bombs active at the stage time (fade and reach computed there). A lane where the
/// bomb does not push adds `±0.0`, as the scalar reference's skipped bomb adds `+0.0`:
/// the sums start at `+0.0`, so both give the same bits.
#[inline(always)]
pub fn bomb_sums_block<L: Lanes>(bombs: &[ActiveBomb], q: &[LaneVec3<L>; 3]) -> [LaneVec3<L>; 3] {
    let mut sums = [LaneVec3::<L>::zero(); 3];
    for j in 0..3 {
        let [qx, qy, qz] = q[j].0;
        let g = &mut sums[j].0;
        for bomb in bombs {
            let [ox, oy, oz] = bomb.origin;
            let [a, b, c] = bomb.abc;
            let (dx, dy, dz) = (qx - L::splat(ox), qy - L::splat(oy), qz - L::splat(oz));
            let d = (dx * dx + dy * dy + dz * dz).sqrt();
            let denom = (d * d) * L::splat(a) + d * L::splat(b) + L::splat(c);
            // d = 0 divides by zero here; keep_where_in drops that lane.
            let w = (L::splat(bomb.fade) / (d * denom)).keep_where_in(d, 0.0, bomb.reach);
            g[0] += dx * w;
            g[1] += dy * w;
            g[2] += dz * w;
        }
    }
    sums
}

/// The mean `((G_0 + G_1) + G_2)·(1/3)` of three per-vertex values, in that order
/// (docs/model.md §2: bombs are summed per vertex first, so two identical bombs give exactly
/// twice the acceleration of one; doubling commutes with rounding).
#[inline(always)]
pub fn vertex_mean<V: Add<Output = V> + Mul<f32, Output = V>>([g0, g1, g2]: [V; 3]) -> V {
    ((g0 + g1) + g2) * (1.0 / 3.0)
}

/// `A_i(t, x_i) = (1/3) Σ_j Σ_k g_k(t, r_ij + x_i)` of docs/model.md §2.
pub fn fragment_acceleration(bombs: &[Bomb], t: f32, rest: &[Vec3; 3], x: Vec3) -> Vec3 {
    vertex_mean(bomb_sums(bombs, t, &rest.map(|r| r + x)))
}

/// [`fragment_acceleration`] of the [`crate::lanes::LANES`] fragments of one block
/// with displacement `x`, over the bombs active at the stage time.
#[inline(always)]
pub fn fragment_acceleration_block<L: Lanes>(
    rest: &RestBlock,
    x: &LaneVec3<L>,
    bombs: &[ActiveBomb],
) -> LaneVec3<L> {
    vertex_mean(bomb_sums_block(bombs, &block_vertices(rest, x)))
}

/// The vertices `r_ij + x_i` of the fragments of one block (paper mode).
#[inline(always)]
pub fn block_vertices<L: Lanes>(rest: &RestBlock, x: &LaneVec3<L>) -> [LaneVec3<L>; 3] {
    [
        rest_vertex(rest, 0) + *x,
        rest_vertex(rest, 1) + *x,
        rest_vertex(rest, 2) + *x,
    ]
}

/// Rest vertex `j` of the fragments of a block, as lanes.
#[inline(always)]
fn rest_vertex<L: Lanes>(rest: &RestBlock, j: usize) -> LaneVec3<L> {
    let r = &rest.r;
    LaneVec3::from_rows(&[r[3 * j], r[3 * j + 1], r[3 * j + 2]])
}
