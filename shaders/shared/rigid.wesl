// The rigid RK4 step of docs/model.md §5.3–5.4 on the 13 numbers `(x, u, q, ℓ)`, written once
// for `rigid_step` and `rigid_window`, through the force seam's per-vertex sums
// (`vertex_sums`). WESL feature `rotation`: off, the state is `(x, u)` with vertices
// exactly `r_j + x` (docs/model.md §2) and `u' = (s·A + g) − k_d·u`. GPU twin of `rigid_rates`,
// `rigid_fragment` and `moving_fragment` (crates/sim/src/rigid_step.rs).

import package::shared::bomb::VertexSums;
import package::shared::forces::{Stage, vertex_sums};
import package::shared::fragments::{BodyConsts, Lane, Spin, load_spin, store_spin, store_state};
import package::shared::pose::{Placed, Pose, Shape, cap_spin, limit_turn, placed_fragment, rotation, shape_of, unit_quat, world_inverse};
import package::shared::vec3::{cross3, dot3, mean3};

// The state of a rigid fragment, or its derivative. Without rotation `q` and `l` stay
// at their start values. `capped` counts the cap's applications (docs/model.md §5.6); it is
// carried, not integrated: derivatives have 0 there.
struct Rigid {
    x: vec3<f32>,
    u: vec3<f32>,
    q: vec4<f32>,
    l: vec3<f32>,
    capped: f32,
}

// What the derivative reads of a fragment: its rest shape and its constants.
struct Body {
    shape: Shape,
    k: BodyConsts,
}

fn body_of(f: Lane, k: BodyConsts) -> Body {
    return Body(shape_of(f.r0, f.r1, f.r2), k);
}

// The forces on the fragment as a whole (docs/model.md §5.4), and the angular speed cap and
// turn limit of every step's end (docs/model.md §5.6), all read from uniforms before any
// branch.
struct Whole {
    g: vec3<f32>,
    kd: f32,
    ka: f32,
    cap: f32,
    turn_cos: f32,
    turn_sin: f32,
}

// `u' = (s·a + g) − k_d·u`.
fn centroid_rate(a: vec3<f32>, u: vec3<f32>, s: f32, w: Whole) -> vec3<f32> {
    return (a * s + w.g) - u * w.kd;
}

fn rigid_rates(st: Stage, b: Body, w: Whole, y: Rigid) -> Rigid {
    return rigid_rates_at(st, b, w, y, place(b, y));
}

// The derivative at `y` whose placement `pl` is `place(b, y)`.
fn rigid_rates_at(st: Stage, b: Body, w: Whole, y: Rigid, pl: Placed) -> Rigid {
    let g = vertex_sums(st, pl.v.p0, pl.v.p1, pl.v.p2);
    let turn = spin_rates(b, w, y, pl.pose, g);
    return Rigid(y.u, centroid_rate(mean3(g.g0, g.g1, g.g2), y.u, b.k.s, w), turn.dq, turn.dl, 0.0);
}

// `q'` and `ℓ'` of docs/model.md §5.3 at pose `p` from the vertex sums `g`: the torque
// `mean_j(d_j × G_j)` scaled by `s`, less `k_a·ℓ`; `q' = ½ (ω, 0) ⊗ q̂`.
struct SpinRates {
    dq: vec4<f32>,
    dl: vec3<f32>,
}

@if(rotation)
fn spin_rates(b: Body, w: Whole, y: Rigid, p: Pose, g: VertexSums) -> SpinRates {
    let torque = mean3(cross3(p.d0, g.g0), cross3(p.d1, g.g1), cross3(p.d2, g.g2));
    let l_rate = torque * b.k.s - y.l * w.ka;
    let omega = world_inverse(p.rot, b.k.jd, b.k.jo, y.l);
    let qv = p.qhat.xyz;
    let dq = (omega * p.qhat.w + cross3(omega, qv)) * 0.5;
    return SpinRates(vec4<f32>(dq, dot3(omega, qv) * -0.5), l_rate);
}

// Rotation off, `q` and `ℓ` keep their start values.
@if(!rotation)
fn spin_rates(b: Body, w: Whole, y: Rigid, p: Pose, g: VertexSums) -> SpinRates {
    return SpinRates(vec4<f32>(0.0), vec3<f32>(0.0));
}

// Where fragment `b` in state `y` is (`placed_fragment`): for the derivative, the ground
// contact and the software variant's ground test alike.
fn place(b: Body, y: Rigid) -> Placed {
    return placed_fragment(b.shape, y.x, y.q);
}

// `y + k·h` on every number.
fn rigid_axpy(y: Rigid, k: Rigid, h: f32) -> Rigid {
    return Rigid(y.x + k.x * h, y.u + k.u * h, y.q + k.q * h, y.l + k.l * h, y.capped);
}

// `y + (k1 + 2k2 + 2k3 + k4)·h6`, then (with rotation) `q ← q̂` and the cap on `ℓ`.
fn rigid_finish(b: Body, w: Whole, y: Rigid, k1: Rigid, k2: Rigid, k3: Rigid, k4: Rigid, h6: f32) -> Rigid {
    let x = y.x + (k1.x + k2.x * 2.0 + k3.x * 2.0 + k4.x) * h6;
    let u = y.u + (k1.u + k2.u * 2.0 + k3.u * 2.0 + k4.u) * h6;
    let q = y.q + (k1.q + k2.q * 2.0 + k3.q * 2.0 + k4.q) * h6;
    let l = y.l + (k1.l + k2.l * 2.0 + k3.l * 2.0 + k4.l) * h6;
    return rigid_normalised(b, w, y.q, Rigid(x, u, q, l, y.capped));
}

// `q ← q̂`, its turn from `start` limited, then `ℓ` capped to `w.cap` with `W` of the
// result (docs/model.md §5.6); counted where either acted.
@if(rotation)
fn rigid_normalised(b: Body, w: Whole, start: vec4<f32>, y: Rigid) -> Rigid {
    let t = limit_turn(start, unit_quat(y.q), w.turn_cos, w.turn_sin);
    let c = cap_spin(rotation(t.q), b.k.jd, b.k.jo, y.l, w.cap);
    return Rigid(y.x, y.u, t.q, c.l, y.capped + select(0.0, 1.0, c.capped || t.limited));
}

@if(!rotation)
fn rigid_normalised(b: Body, w: Whole, start: vec4<f32>, y: Rigid) -> Rigid {
    return y;
}

// One RK4 step (docs/model.md §3's stages) of fragment `b` in state `y`; `s0`, `sh`, `s1` are the
// bombs at t0, t0 + h/2 (stages 2 and 3) and t0 + h.
fn rigid_stages(b: Body, w: Whole, y: Rigid, h: f32, hh: f32, h6: f32, s0: Stage, sh: Stage, s1: Stage) -> Rigid {
    return rigid_stages_at(b, w, y, place(b, y), h, hh, h6, s0, sh, s1);
}

// `rigid_stages` with stage 1's placement `p1 = place(b, y)` given (shared with a
// ground test at the end of the step before).
fn rigid_stages_at(b: Body, w: Whole, y: Rigid, p1: Placed, h: f32, hh: f32, h6: f32, s0: Stage, sh: Stage, s1: Stage) -> Rigid {
    let k1 = rigid_rates_at(s0, b, w, y, p1);
    let k2 = rigid_rates(sh, b, w, rigid_axpy(y, k1, hh));
    let k3 = rigid_rates(sh, b, w, rigid_axpy(y, k2, hh));
    let k4 = rigid_rates(s1, b, w, rigid_axpy(y, k3, h));
    return rigid_finish(b, w, y, k1, k2, k3, k4, h6);
}

// The state of fragment lane `i` whose rest and translation are `f`.
@if(rotation)
fn load_rigid(i: u32, f: Lane) -> Rigid {
    let sp = load_spin(i);
    return Rigid(f.x, f.u, sp.q, sp.l, sp.capped);
}

@if(!rotation)
fn load_rigid(i: u32, f: Lane) -> Rigid {
    return Rigid(f.x, f.u, vec4<f32>(0.0, 0.0, 0.0, 1.0), vec3<f32>(0.0), 0.0);
}

// Writes the state of fragment lane `i`.
@if(rotation)
fn store_rigid(i: u32, y: Rigid) {
    store_state(i, y.x, y.u);
    store_spin(i, Spin(y.q, y.l, y.capped));
}

@if(!rotation)
fn store_rigid(i: u32, y: Rigid) {
    store_state(i, y.x, y.u);
}
