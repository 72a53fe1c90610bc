// The rigid RK4 step of docs/model.md §5.3–5.4 on the 13 numbers `(x, u, q, ℓ)`, written once
// for `rigid_step` and `rigid_window`, through the force seam's per-vertex sums
// (`vertex_sums`). WESL feature `rotation`: off, the state is `(x, u)` with vertices
// exactly `r_j + x` (docs/model.md §2) and `u' = (s·A + g) − k_d·u`. GPU twin of `rigid_rates`,
// `rigid_fragment` and `moving_fragment` (crates/sim/src/rigid_step.rs).

import package::shared::forces::{ONE_THIRD, Stage, vertex_sums};
import package::shared::fragments::{BodyConsts, Lane, Spin, load_spin, store_spin, store_state};
import package::shared::pose::{Pose, Vertices, cap_spin, limit_turn, pose_of, pose_vertices, rest_centroid, rotation, unit_quat, world_inverse};
import package::shared::vec3::{cross3, dot3};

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

// What the derivative reads of a fragment: rest vertices, rest centroid `m`, body
// offsets `ρ_j = r_j − m`, and the per-fragment constants.
struct Body {
    r0: vec3<f32>,
    r1: vec3<f32>,
    r2: vec3<f32>,
    m: vec3<f32>,
    rho0: vec3<f32>,
    rho1: vec3<f32>,
    rho2: vec3<f32>,
    k: BodyConsts,
}

fn body_of(f: Lane, k: BodyConsts) -> Body {
    let m = rest_centroid(f.r0, f.r1, f.r2);
    return Body(f.r0, f.r1, f.r2, m, f.r0 - m, f.r1 - m, f.r2 - m, k);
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

// `((G0 + G1) + G2)·(1/3)`.
fn mean3(a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> vec3<f32> {
    return ((a + b) + c) * ONE_THIRD;
}

// `u' = (s·a + g) − k_d·u`.
fn centroid_rate(a: vec3<f32>, u: vec3<f32>, s: f32, w: Whole) -> vec3<f32> {
    return (a * s + w.g) - u * w.kd;
}

@if(rotation)
fn rigid_rates(st: Stage, b: Body, w: Whole, y: Rigid) -> Rigid {
    return rigid_rates_at(st, b, w, y, place(b, y).pose);
}

// The derivative at `y` whose pose `p` is `place(b, y).pose`.
@if(rotation)
fn rigid_rates_at(st: Stage, b: Body, w: Whole, y: Rigid, p: Pose) -> Rigid {
    let v = pose_vertices(p);
    let g = vertex_sums(st, v.p0, v.p1, v.p2);
    let torque = mean3(cross3(p.d0, g.g0), cross3(p.d1, g.g1), cross3(p.d2, g.g2));
    let l_rate = torque * b.k.s - y.l * w.ka;
    let omega = world_inverse(p.rot, b.k.jd, b.k.jo, y.l);
    let qv = p.qhat.xyz;
    let dq = (omega * p.qhat.w + cross3(omega, qv)) * 0.5;
    return Rigid(y.u, centroid_rate(mean3(g.g0, g.g1, g.g2), y.u, b.k.s, w), vec4<f32>(dq, dot3(omega, qv) * -0.5), l_rate, 0.0);
}

@if(!rotation)
fn rigid_rates(st: Stage, b: Body, w: Whole, y: Rigid) -> Rigid {
    let g = vertex_sums(st, b.r0 + y.x, b.r1 + y.x, b.r2 + y.x);
    return Rigid(y.u, centroid_rate(mean3(g.g0, g.g1, g.g2), y.u, b.k.s, w), vec4<f32>(0.0), vec3<f32>(0.0), 0.0);
}

// Rotation off, the pose is not used: the vertices are `r_j + x`.
@if(!rotation)
fn rigid_rates_at(st: Stage, b: Body, w: Whole, y: Rigid, p: Pose) -> Rigid {
    return rigid_rates(st, b, w, y);
}

// Where fragment `b` in state `y` is: its pose (with rotation) and its current vertices,
// each computed as the derivative and the ground contact compute them.
struct Placement {
    pose: Pose,
    v: Vertices,
}

@if(rotation)
fn place(b: Body, y: Rigid) -> Placement {
    let p = pose_of(b.m, b.rho0, b.rho1, b.rho2, y.x, y.q);
    return Placement(p, pose_vertices(p));
}

@if(!rotation)
fn place(b: Body, y: Rigid) -> Placement {
    let p = pose_of(b.m, b.rho0, b.rho1, b.rho2, y.x, y.q);
    return Placement(p, Vertices(b.r0 + y.x, b.r1 + y.x, b.r2 + y.x));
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
    // Where the cap does not act, `ℓ` itself, not `ℓ·1`: a multiply the compiler may fuse
    // differently per kernel variant, which must give the same bits.
    return Rigid(y.x, y.u, t.q, select(y.l, c.xyz, c.w < 1.0), y.capped + select(0.0, 1.0, c.w < 1.0 || t.limited));
}

@if(!rotation)
fn rigid_normalised(b: Body, w: Whole, start: vec4<f32>, y: Rigid) -> Rigid {
    return y;
}

// One RK4 step (docs/model.md §3's stages) of fragment `b` in state `y`; `s0`, `sh`, `s1` are the
// bombs at t0, t0 + h/2 (stages 2 and 3) and t0 + h.
fn rigid_stages(b: Body, w: Whole, y: Rigid, h: f32, hh: f32, h6: f32, s0: Stage, sh: Stage, s1: Stage) -> Rigid {
    return rigid_stages_at(b, w, y, place(b, y).pose, h, hh, h6, s0, sh, s1);
}

// `rigid_stages` with stage 1's pose `p1 = place(b, y).pose` given (shared with a
// ground test at the end of the step before).
fn rigid_stages_at(b: Body, w: Whole, y: Rigid, p1: Pose, h: f32, hh: f32, h6: f32, s0: Stage, sh: Stage, s1: Stage) -> Rigid {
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
