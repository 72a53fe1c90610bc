// Where a rigid fragment is (docs/model.md §5.1, §5.3): `q̂`, `R(q̂)`, the rest centroid and the
// current vertices `p_j = c + R(q̂)·ρ_j`, written once as `placed_fragment` for the
// kernels (RK4, ground and ball contact) and the render shaders (no bindings here, so
// they may import it). GPU twin of `unit`, `rotation`, `mat_vec`, `mat_t_vec`,
// `world_inverse_inertia` and `Pose` (crates/sim/src/rigid_step.rs), in their
// operation order. WESL feature `rotation`: off, fragments only translate.

import package::shared::vec3::{dot3, mean3};

// `q·(1/|q|)` with `|q|² = ((x² + y²) + z²) + w²`.
fn unit_quat(q: vec4<f32>) -> vec4<f32> {
    let inv = 1.0 / sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
    return vec4<f32>(q.x * inv, q.y * inv, q.z * inv, q.w * inv);
}

// `R(q̂)` by rows, for a unit quaternion `(x, y, z, w)`.
struct Rot {
    r0: vec3<f32>,
    r1: vec3<f32>,
    r2: vec3<f32>,
}

fn rotation(q: vec4<f32>) -> Rot {
    let x = q.x;
    let y = q.y;
    let z = q.z;
    let w = q.w;
    return Rot(
        vec3<f32>(1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - z * w), 2.0 * (x * z + y * w)),
        vec3<f32>(2.0 * (x * y + z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - x * w)),
        vec3<f32>(2.0 * (x * z - y * w), 2.0 * (y * z + x * w), 1.0 - 2.0 * (x * x + y * y)),
    );
}

// `R·v`, each component `(R_a0·v0 + R_a1·v1) + R_a2·v2`.
fn rot_mul(r: Rot, v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(dot3(r.r0, v), dot3(r.r1, v), dot3(r.r2, v));
}

// `Rᵀ·v = (r0·v0 + r1·v1) + r2·v2`.
fn rot_t_mul(r: Rot, v: vec3<f32>) -> vec3<f32> {
    return r.r0 * v.x + r.r1 * v.y + r.r2 * v.z;
}

// `W·v = R·(J⁻¹·(Rᵀ·v))`: the world inverse inertia (per unit mass) applied to `v`;
// `jd` = J⁻¹ (xx, yy, zz), `jo` = (xy, xz, yz).
fn world_inverse(r: Rot, jd: vec3<f32>, jo: vec3<f32>, v: vec3<f32>) -> vec3<f32> {
    let b = rot_t_mul(r, v);
    let jb = vec3<f32>(
        jd.x * b.x + jo.x * b.y + jo.y * b.z,
        jo.x * b.x + jd.y * b.y + jo.z * b.z,
        jo.y * b.x + jo.z * b.y + jd.z * b.z,
    );
    return rot_mul(r, jb);
}

// The angular speed cap of docs/model.md §5.6 on `ℓ`: `ℓ·f` with `f` = `cap_factor` of
// `W ℓ` where `f < 1` (`capped`), else `ℓ` itself. GPU twin of `cap_spin`
// (crates/sim/src/rigid_step.rs).
struct Capped {
    l: vec3<f32>,
    capped: bool,
}

// Not `ℓ·1` where the cap does not act: a multiply the compiler may fuse differently
// per kernel variant, which must give the same bits.
fn cap_spin(r: Rot, jd: vec3<f32>, jo: vec3<f32>, l: vec3<f32>, cap: f32) -> Capped {
    let f = cap_factor(world_inverse(r, jd, jo, l), cap);
    return Capped(select(l, l * f, f < 1.0), f < 1.0);
}

// `min(cap/|ω|, 1)` where `|ω|² > cap²`, else exactly 1 (at rest too: no division by 0).
// Twin of `cap_factor`.
fn cap_factor(omega: vec3<f32>, cap: f32) -> f32 {
    let w2 = dot3(omega, omega);
    return select(1.0, min(cap / sqrt(w2), 1.0), w2 > cap * cap);
}

// `((a.x·b.x + a.y·b.y) + a.z·b.z) + a.w·b.w`.
fn dot4(a: vec4<f32>, b: vec4<f32>) -> f32 {
    return a.x * b.x + a.y * b.y + a.z * b.z + a.w * b.w;
}

// The step's turn limit (docs/model.md §5.6) on the unit `q1` reached from the unit `q0`:
// where `|q0·q1| < cos`, the orientation `q0·cos + r̂·sin` (`r = ±q1 − |c|·q0`), else
// `q1`. GPU twin of `limit_turn` (crates/sim/src/rigid_step.rs).
struct Turned {
    q: vec4<f32>,
    limited: bool,
}

// Branch-free: the software variant's subgroup sums must not follow a divergent return.
fn limit_turn(q0: vec4<f32>, q1: vec4<f32>, cos_lim: f32, sin_lim: f32) -> Turned {
    let c = dot4(q0, q1);
    let limited = -max(c, -c) > -cos_lim;
    let sign = select(-1.0, 1.0, c > 0.0);
    let r = q1 * sign - q0 * (c * sign);
    let inv = 1.0 / sqrt(select(1.0, dot4(r, r), limited));
    return Turned(select(q1, q0 * cos_lim + (r * inv) * sin_lim, limited), limited);
}

// A fragment's rest shape: rest vertices `r_j`, rest centroid `m = ((r0 + r1) + r2)·(1/3)`
// and body offsets `ρ_j = r_j − m` (docs/model.md §5.1).
struct Shape {
    r0: vec3<f32>,
    r1: vec3<f32>,
    r2: vec3<f32>,
    m: vec3<f32>,
    rho0: vec3<f32>,
    rho1: vec3<f32>,
    rho2: vec3<f32>,
}

fn shape_of(r0: vec3<f32>, r1: vec3<f32>, r2: vec3<f32>) -> Shape {
    let m = mean3(r0, r1, r2);
    return Shape(r0, r1, r2, m, r0 - m, r1 - m, r2 - m);
}

// A fragment's pose: `R(q̂)`, the centroid `c = m + x` and the offsets `d_j = R·ρ_j`.
struct Pose {
    qhat: vec4<f32>,
    rot: Rot,
    c: vec3<f32>,
    d0: vec3<f32>,
    d1: vec3<f32>,
    d2: vec3<f32>,
}

// The pose of a fragment with rest centroid `m`, body offsets `rho0..2`, displacement
// `x` and orientation `q` (not necessarily unit).
fn pose_of(m: vec3<f32>, rho0: vec3<f32>, rho1: vec3<f32>, rho2: vec3<f32>, x: vec3<f32>, q: vec4<f32>) -> Pose {
    let qhat = unit_quat(q);
    let rot = rotation(qhat);
    return Pose(qhat, rot, m + x, rot_mul(rot, rho0), rot_mul(rot, rho1), rot_mul(rot, rho2));
}

// The current vertices `c + d_j` of fragment pose `p`.
struct Vertices {
    p0: vec3<f32>,
    p1: vec3<f32>,
    p2: vec3<f32>,
}

fn pose_vertices(p: Pose) -> Vertices {
    return Vertices(p.c + p.d0, p.c + p.d1, p.c + p.d2);
}

// Where a fragment is: its pose and its current vertices.
struct Placed {
    pose: Pose,
    v: Vertices,
}

// Fragment `s` at displacement `x` and orientation `q` (not necessarily unit): `c = m + x`,
// `p_j = c + R(q̂)·ρ_j` (docs/model.md §5.1).
@if(rotation)
fn placed_fragment(s: Shape, x: vec3<f32>, q: vec4<f32>) -> Placed {
    let p = pose_of(s.m, s.rho0, s.rho1, s.rho2, x, q);
    return Placed(p, pose_vertices(p));
}

// Rotation off, `q` is not read: `R = I`, `c = m + x` and the vertices are `r_j + x`
// (docs/model.md §2), not `c + ρ_j`, which rounds otherwise.
@if(!rotation)
fn placed_fragment(s: Shape, x: vec3<f32>, q: vec4<f32>) -> Placed {
    let id = Rot(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(0.0, 0.0, 1.0));
    let p = Pose(vec4<f32>(0.0, 0.0, 0.0, 1.0), id, s.m + x, s.rho0, s.rho1, s.rho2);
    return Placed(p, Vertices(s.r0 + x, s.r1 + x, s.r2 + x));
}
