// The ground contact of docs/model.md §5.5 for one fragment, after its RK4 step and the ball
// contact: which vertices are below the plane `y = y_g` and touch it, how deep, and the
// contact point; then the contact of shared/contact.wesl along `n = (0, 1, 0)`. WESL
// feature `rotation`: off, `W = 0` and the vertices are `r_j + x`. GPU twin of
// crates/sim/src/ground_contact.rs.

import package::shared::contact::{Surface, contact_impulse};
import package::shared::physics::PhysicsParams;
import package::shared::pose::Placed;
import package::shared::rigid::{Body, Rigid, place};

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
    let v = pl.v;
    if (!(v.p0.y < yg) && !(v.p1.y < yg) && !(v.p2.y < yg)) {
        return y;
    }
    let bounce = 2.0 * ph.gravity.w * ph.h;
    let touch = 2.0 * bounce * ph.h;
    let d = depth_below(pl, yg);
    var acc = Touching(0u, vec3<f32>(0.0));
    acc = touching(acc, v.p0, yg, d, touch);
    acc = touching(acc, v.p1, yg, d, touch);
    acc = touching(acc, v.p2, yg, d, touch);
    let r = acc.sum / f32(acc.n) - pl.pose.c;
    let s = Surface(ph.restitution, ph.friction, bounce, touch, ph.spin_cap);
    return contact_impulse(b, pl, y, r, vec3<f32>(0.0, 1.0, 0.0), d, s);
}
