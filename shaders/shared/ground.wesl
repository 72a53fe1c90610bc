// The ground contact of docs/model.md §5.5 for one fragment, after its RK4 step and the ball
// contact: push out of the plane `y = y_g` (normal n = (0, 1, 0)), then an impulse at
// the mean of the vertices touching it, with restitution and Coulomb friction. WESL feature
// `rotation`: off, `W = 0` and the vertices are `r_j + x`. GPU twin of
// crates/sim/src/ground_contact.rs.

import package::shared::physics::PhysicsParams;
import package::shared::pose::{Placed, cap_spin, world_inverse};
import package::shared::rigid::{Body, Rigid, place};
import package::shared::vec3::{cross3, dot3};

// `W·v` (0 without rotation).
@if(rotation)
fn w_times(pl: Placed, b: Body, v: vec3<f32>) -> vec3<f32> {
    return world_inverse(pl.pose.rot, b.k.jd, b.k.jo, v);
}

@if(!rotation)
fn w_times(pl: Placed, b: Body, v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(0.0);
}

// `1 + d·((W (r × d)) × r)`: the inverse effective mass along unit `d` at `r`.
fn inverse_mass(pl: Placed, b: Body, r: vec3<f32>, d: vec3<f32>) -> f32 {
    return 1.0 + dot3(d, cross3(w_times(pl, b, cross3(r, d)), r));
}

// The deepest penetration below the plane `yg` of the three vertices (0 when none is).
fn depth_below(pl: Placed, yg: f32) -> f32 {
    return max(max(max(yg - pl.v.p0.y, yg - pl.v.p1.y), yg - pl.v.p2.y), 0.0);
}

// Vertex `p` touches the plane `yg` after the push-out `d`: it was below, or it is within
// `touch` above; adds it to the contact sum.
struct Touching {
    n: u32,
    sum: vec3<f32>,
}

fn touching(acc: Touching, p: vec3<f32>, yg: f32, d: f32, touch: f32) -> Touching {
    if (!(p.y < yg) && !(p.y + d < yg + touch)) {
        return acc;
    }
    return Touching(acc.n + 1u, acc.sum + p);
}

// `y` after the ground contact of docs/model.md §5.5 with the constants `ph`, with the resting
// contact of ARCHITECTURE.md (touching vertices in the contact point, the resting rule).
fn touch_ground(b: Body, y: Rigid, ph: PhysicsParams) -> Rigid {
    let yg = ph.ground_height;
    let pl = place(b, y);
    if (!(pl.v.p0.y < yg) && !(pl.v.p1.y < yg) && !(pl.v.p2.y < yg)) {
        return y;
    }
    let bounce = 2.0 * ph.gravity.w * ph.h;
    let touch = 2.0 * bounce * ph.h;
    let d = depth_below(pl, yg);
    var acc = Touching(0u, vec3<f32>(0.0));
    acc = touching(acc, pl.v.p0, yg, d, touch);
    acc = touching(acc, pl.v.p1, yg, d, touch);
    acc = touching(acc, pl.v.p2, yg, d, touch);
    var out = y;
    out.x.y += d;
    let r = acc.sum / f32(acc.n) - pl.pose.c;
    let vp = y.u + cross3(w_times(pl, b, y.l), r);
    let vn = vp.y;
    if (!(vn < 0.0)) {
        return out;
    }
    let n = vec3<f32>(0.0, 1.0, 0.0);
    let bounces = -vn > bounce;
    let e = select(0.0, ph.restitution, bounces);
    let jn = -(1.0 + e) * vn / inverse_mass(pl, b, r, n);
    let vt = vp - n * vn;
    let vt_len = sqrt(dot3(vt, vt));
    var delta = n * jn;
    var held = true;
    if (vt_len > 1e-12) {
        let t = vt / vt_len;
        let stick = vt_len / inverse_mass(pl, b, r, t);
        let limit = ph.friction * jn;
        delta = n * jn - t * min(limit, stick);
        held = stick <= limit;
    }
    out.u = y.u + delta;
    out = add_spin(pl, b, out, r, delta, ph.spin_cap);
    if (!bounces && held && rests(pl, b, out, bounce, touch)) {
        out.u = vec3<f32>(0.0);
        out.l = vec3<f32>(0.0);
    }
    return out;
}

// The resting rule: the fragment lies flat (its vertices' heights within `touch`) and
// every vertex moves slower than `bounce`.
fn rests(pl: Placed, b: Body, y: Rigid, bounce: f32, touch: f32) -> bool {
    let high = max(max(pl.v.p0.y, pl.v.p1.y), pl.v.p2.y);
    let low = min(min(pl.v.p0.y, pl.v.p1.y), pl.v.p2.y);
    let omega = w_times(pl, b, y.l);
    let c = pl.pose.c;
    return high - low <= touch && slow(y.u, omega, pl.v.p0 - c, bounce)
        && slow(y.u, omega, pl.v.p1 - c, bounce) && slow(y.u, omega, pl.v.p2 - c, bounce);
}

fn slow(u: vec3<f32>, omega: vec3<f32>, r: vec3<f32>, bounce: f32) -> bool {
    let v = u + cross3(omega, r);
    return sqrt(dot3(v, v)) <= bounce;
}

// `ℓ + r × Δ` with rotation, capped (docs/model.md §5.6) and counted; `y` unchanged without.
@if(rotation)
fn add_spin(pl: Placed, b: Body, y: Rigid, r: vec3<f32>, delta: vec3<f32>, cap: f32) -> Rigid {
    let c = cap_spin(pl.pose.rot, b.k.jd, b.k.jo, y.l + cross3(r, delta), cap);
    var out = y;
    out.l = c.l;
    out.capped = y.capped + select(0.0, 1.0, c.capped);
    return out;
}

@if(!rotation)
fn add_spin(pl: Placed, b: Body, y: Rigid, r: vec3<f32>, delta: vec3<f32>, cap: f32) -> Rigid {
    return y;
}
