// The force seam (docs/model.md §2): the per-vertex sums `G_ij` of a fragment at one stage, and
// the acceleration the integrators compose from them. GPU twin of the CPU force seam
// (crates/sim/src/forces.rs). Each kernel links its own bomb source behind the same `Stage` and
// `bomb_sums`: WESL feature `window` picks the planned window of `rk4_window`,
// `culled` the reach grid of `rk4_step_culled`, otherwise the bomb buffer of
// `rk4_step` and `accel_probe`.

import package::shared::bomb::VertexSums;
import package::shared::vec3::mean3;
@publish @if(window) import package::shared::bombs_window::{Stage, bomb_sums};
@publish @if(culled) import package::shared::bombs_culled::{Stage, bomb_sums};
@publish @if(!window && !culled) import package::shared::bombs_buffer::{Stage, bomb_sums};

// `G_i0`, `G_i1`, `G_i2`: every force's terms at the vertices `q0`, `q1`, `q2` at
// `stage`, summed per vertex. A new force adds its per-vertex terms here.
fn vertex_sums(stage: Stage, q0: vec3<f32>, q1: vec3<f32>, q2: vec3<f32>) -> VertexSums {
    return bomb_sums(stage, q0, q1, q2);
}

// `A_i(t, x_i)` of the fragment with rest vertices r0, r1, r2 at displacement `x`: the
// vertex sums added in vertex order, scaled by 1/3 (summing per vertex first makes two
// identical bombs give exactly twice the push of one, docs/model.md §3 "sum").
fn acceleration(stage: Stage, r0: vec3<f32>, r1: vec3<f32>, r2: vec3<f32>, x: vec3<f32>) -> vec3<f32> {
    let g = vertex_sums(stage, r0 + x, r1 + x, r2 + x);
    return mean3(g.g0, g.g1, g.g2);
}
