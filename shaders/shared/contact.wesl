// A rigid fragment's contact with a collider surface (docs/model.md §5.5), written for
// any unit normal `n` pointing out of the collider: the push-out by the depth along `n`,
// the impulse with restitution and Coulomb friction at the contact point, the spin cap
// and the resting rule. The ground (shared/ground.wesl) calls it with `n = (0, 1, 0)`;
// a mesh collider (docs/model.md §8) will call it with its triangle's normal. WESL
// feature `rotation`: off, `W = 0` and `ℓ` is left alone. GPU twin of `ground_fragment`
// (crates/sim/src/ground_contact.rs).

import package::shared::pose::{Placed, cap_spin, world_inverse};
import package::shared::rigid::{Body, Rigid};
import package::shared::vec3::{cross3, dot3};

// The constants of a contact: restitution `e`, friction `μ`, the bounce speed `v_b`
// (slower impacts do not bounce), the touch distance `τ` of the resting rule and the
// spin cap `ω_cap` (docs/model.md §5.5, §5.6).
struct Surface {
    e: f32,
    mu: f32,
    bounce: f32,
    touch: f32,
    cap: f32,
}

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

// `u + ω × r`: the velocity of the point at `r` from the centroid.
fn point_velocity(u: vec3<f32>, omega: vec3<f32>, r: vec3<f32>) -> vec3<f32> {
    return u + cross3(omega, r);
}

// `y` after its contact at `r` (from the centroid `pl.pose.c`, before the push) with
// normal `n` and penetration `depth ≥ 0`, `pl` its placement: `x += n·depth`; then,
// where the contact point moves into the surface (`v_n < 0`), the impulse `Δ` on `u`
// and `ℓ`, the cap, and the resting rule.
//
// The ground's `n = (0, 1, 0)` gives the plane-only code's bits, for finite numbers:
// `v·n = (v.x·0 + v.y·1) + v.z·0` and `x + n·d` add only exact products (±0 and the
// number itself, fused or not), so they equal `v.y` and `(x.x, x.y + d, x.z)` up to the
// sign of a zero. A zero `v_n` separates either way; `x` starts at +0 and only has
// numbers added, so it holds no −0. The heights `p_j·n` of the resting rule likewise
// equal `p_j.y`, and `n·v_n`, `n·j_n`, `W (r × n)` were already written with `n`.
fn contact_impulse(b: Body, pl: Placed, y: Rigid, r: vec3<f32>, n: vec3<f32>, depth: f32, s: Surface) -> Rigid {
    var out = y;
    out.x = y.x + n * depth;
    let vp = point_velocity(y.u, w_times(pl, b, y.l), r);
    let vn = dot3(vp, n);
    if (!(vn < 0.0)) {
        return out;
    }
    let bounces = -vn > s.bounce;
    let e = select(0.0, s.e, bounces);
    let jn = -(1.0 + e) * vn / inverse_mass(pl, b, r, n);
    let vt = vp - n * vn;
    let vt_len = sqrt(dot3(vt, vt));
    var delta = n * jn;
    var held = true;
    // `|v_t| ≤ 1e-12`: no tangential motion, no friction (`TANGENT_EPSILON`).
    if (vt_len > 1e-12) {
        let t = vt / vt_len;
        let stick = vt_len / inverse_mass(pl, b, r, t);
        let limit = s.mu * jn;
        delta = n * jn - t * min(limit, stick);
        held = stick <= limit;
    }
    out.u = y.u + delta;
    out = add_spin(pl, b, out, r, delta, s.cap);
    if (!bounces && held && rests(pl, b, out, n, s.bounce, s.touch)) {
        out.u = vec3<f32>(0.0);
        out.l = vec3<f32>(0.0);
    }
    return out;
}

// The resting rule: the fragment lies flat (its vertices' heights along `n`, before the
// push, within `touch`) and every vertex moves slower than `bounce`.
fn rests(pl: Placed, b: Body, y: Rigid, n: vec3<f32>, bounce: f32, touch: f32) -> bool {
    let h0 = dot3(pl.v.p0, n);
    let h1 = dot3(pl.v.p1, n);
    let h2 = dot3(pl.v.p2, n);
    let omega = w_times(pl, b, y.l);
    let c = pl.pose.c;
    return max(max(h0, h1), h2) - min(min(h0, h1), h2) <= touch && slow(y.u, omega, pl.v.p0 - c, bounce)
        && slow(y.u, omega, pl.v.p1 - c, bounce) && slow(y.u, omega, pl.v.p2 - c, bounce);
}

fn slow(u: vec3<f32>, omega: vec3<f32>, r: vec3<f32>, bounce: f32) -> bool {
    let v = point_velocity(u, omega, r);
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
