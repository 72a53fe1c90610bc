// Collision via explosion (docs/model.md §4): what the contact kernels share. GPU twin of
// `crates/sim/src/ball_contact.rs`.
//
// Spawned bombs must come out in fragment order whatever the scheduling, so one
// contact pass is three dispatches per chunk:
//   1. `ball_contact_count`: one thread per block decides the contacts of its 8 lanes
//      and stores them as a mask (bits 0–7 contact, bits 8–15 "spawns a bomb"); each
//      workgroup of 64 blocks writes how many bombs it spawns.
//   2. `spawn_scan`: exclusive prefix sum of those counts, starting at the current bomb
//      count, which it then advances.
//   3. `ball_contact_scatter`: one thread per block pushes its contacts out, marks them
//      hit and writes their bombs at its offset, in lane order.
// The decisions are made once (step 1), so steps 1 and 3 can never disagree. Hit flags
// are one u32 word per block (the CPU's u8, widened). Kernels 1 and 3 share one bind
// group layout, declared here.
//
// WESL feature `rotation` (docs/model.md §5.3 on): the contact is with the current rotated
// triangle and normal (`p_j = c + R(q̂)ρ_j`, `n = normalize(R(q̂)·n_rest)`), so `l` is
// computed here from that normal, and binding 9 is the spin buffer instead of
// `strength`. Off, everything is exactly the paper's.

import package::shared::bomb::{Bomb, is_inf};
import package::shared::fragments::{LANES, rest_vertex, state_rows};
@if(rotation) import package::shared::fragments::load_spin;
import package::shared::pose::{Placed, Shape, placed_fragment, shape_of};
@if(rotation) import package::shared::pose::rot_mul;
import package::shared::step::{ChunkInfo, StepParams};
import package::shared::vec3::{cross3, dot3};

// Keep in sync with `BallParams` in crates/gpu/src/layout.rs. Without rotation `vhat`,
// `speed` and `k` are informational: the kernels read `l` from `strength`.
struct BallParams {
    velocity: vec4<f32>,
    vhat: vec4<f32>,
    radius: f32,
    speed: f32,
    k: f32,
    duration: f32,
    a0: f32,
    b0: f32,
    c0: f32,
    p0: f32,
}

@group(0) @binding(2) var<storage, read_write> hit: array<u32>;
@group(0) @binding(3) var<storage, read_write> bombs: array<Bomb>;
@group(0) @binding(4) var<storage, read_write> masks: array<u32>;
@group(0) @binding(5) var<storage, read_write> groups: array<u32>;
@group(0) @binding(6) var<uniform> step: StepParams;
@group(0) @binding(7) var<uniform> chunk: ChunkInfo;
@group(0) @binding(8) var<uniform> ball: BallParams;
// `l = |v̂·n̂|^k · |v|` per fragment (0: spawns no bomb), computed on the host: it only
// depends on the rest normal, and GPU `pow` is not correctly rounded, which would
// shift the spawned bombs' fronts by an ulp and flip front-arrival ties.
@if(!rotation) @group(0) @binding(9) var<storage, read> strength: array<f32>;

fn normalize_or_zero(v: vec3<f32>) -> vec3<f32> {
    let len = sqrt(dot3(v, v));
    if (len > 0.0 && !is_inf(len)) {
        return v * (1.0 / len);
    }
    return vec3<f32>(0.0);
}

struct Contact {
    found: bool,
    q: vec3<f32>,
    push: f32,
    n: vec3<f32>,
}

// The current triangle and unit normal of a fragment.
struct Triangle {
    a: vec3<f32>,
    b: vec3<f32>,
    c: vec3<f32>,
    n: vec3<f32>,
}

// The unit rest normal `normalize((r1 − r0) × (r2 − r0))` (0 for a degenerate triangle), as
// the CPU's `rest_normal`.
fn rest_normal(s: Shape) -> vec3<f32> {
    return normalize_or_zero(cross3(s.r1 - s.r0, s.r2 - s.r0));
}

// The orientation of fragment (b, l); rotation off, `placed_fragment` does not read it.
@if(rotation)
fn stored_quat(b: u32, l: u32) -> vec4<f32> {
    return load_spin(b * LANES + l).q;
}

@if(!rotation)
fn stored_quat(b: u32, l: u32) -> vec4<f32> {
    return vec4<f32>(0.0, 0.0, 0.0, 1.0);
}

// The current unit normal `normalize(R(q̂)·n_rest)` (`current_normal` of
// crates/sim/src/rigid_step.rs); paper mode: the fragment only translates, so its
// normal is the rest normal.
@if(rotation)
fn current_normal(pl: Placed, n_rest: vec3<f32>) -> vec3<f32> {
    return normalize_or_zero(rot_mul(pl.pose.rot, n_rest));
}

@if(!rotation)
fn current_normal(pl: Placed, n_rest: vec3<f32>) -> vec3<f32> {
    return n_rest;
}

// The current triangle (`placed_fragment`: `r_j + x`, or `c + R(q̂)ρ_j` with rotation)
// and unit normal of fragment (b, l).
fn current_triangle(b: u32, l: u32) -> Triangle {
    let s = shape_of(rest_vertex(b, l, 0u), rest_vertex(b, l, 1u), rest_vertex(b, l, 2u));
    let pl = placed_fragment(s, state_rows(b, l, 0u), stored_quat(b, l));
    return Triangle(pl.v.p0, pl.v.p1, pl.v.p2, current_normal(pl, rest_normal(s)));
}

// `l = |v̂·n̂|^k · |v|` of fragment (b, l) whose current normal is `n`; 0 when it spawns
// no bomb. Paper mode: the host's, from the rest normal.
@if(!rotation)
fn spawn_strength(b: u32, l: u32, n: vec3<f32>) -> f32 {
    return strength[b * LANES + l];
}

// With rotation the normal turns, so `l` is computed here (`contact_strength`).
@if(rotation)
fn spawn_strength(b: u32, l: u32, n: vec3<f32>) -> f32 {
    return contact_strength(ball.vhat.xyz, ball.speed, ball.k, n);
}

// `SpawnLaw::strength` of a contact moving along `vhat` at `speed` with exponent `k`
// on a fragment of unit normal `n`: `k` of 0, ½, 1 and 2 (the usual ones) exactly as
// the host's `powf` rounds them, any other `k` by GPU `pow`; 0 when it spawns none.
fn contact_strength(vhat: vec3<f32>, speed: f32, k: f32, n: vec3<f32>) -> f32 {
    let c = abs(dot3(vhat, n));
    var p = pow(c, k);
    if (k == 0.0) {
        p = 1.0;
    } else if (k == 0.5) {
        p = sqrt(c);
    } else if (k == 1.0) {
        p = c;
    } else if (k == 2.0) {
        p = c * c;
    } else if (c == 0.0) {
        p = 0.0;
    }
    let s = p * speed;
    return select(0.0, s, s != 0.0 && !is_inf(s));
}

// `closest_point_on_triangle` and `contact` of ball_contact.rs for fragment (b, l).
fn fragment_contact(b: u32, l: u32) -> Contact {
    let tri = current_triangle(b, l);
    let n = tri.n;
    let ta = tri.a;
    let tb = tri.b;
    let tc = tri.c;
    let p = step.centre.xyz;

    let proj = p - n * dot3(p - ta, n);
    let inside = dot3(cross3(tb - ta, proj - ta), n) >= 0.0
        && dot3(cross3(tc - tb, proj - tb), n) >= 0.0
        && dot3(cross3(ta - tc, proj - tc), n) >= 0.0;
    var q = proj;
    var e = 0.0;
    if (!inside) {
        var best = 0.0;
        for (var i = 0u; i < 3u; i++) {
            var s = ta;
            var en = tb;
            if (i == 1u) { s = tb; en = tc; }
            if (i == 2u) { s = tc; en = ta; }
            let d = en - s;
            let t = clamp(dot3(p - s, d) / dot3(d, d), 0.0, 1.0);
            let cand = s + d * t;
            let dq = cand - p;
            let dist2 = dot3(dq, dq);
            if (i == 0u || dist2 < best) {
                best = dist2;
                q = cand;
            }
        }
        let pe = proj - q;
        e = sqrt(dot3(pe, pe));
    }
    var out: Contact;
    out.found = false;
    out.q = q;
    out.push = 0.0;
    out.n = n;
    let qc = q - p;
    let r = ball.radius;
    if (sqrt(dot3(qc, qc)) >= r) {
        return out;
    }
    let h0 = dot3(p - ta, n);
    // On the plane itself the ball pushes the fragment the way it is moving.
    var side = 1.0;
    if (h0 < 0.0 || (h0 == 0.0 && dot3(ball.velocity.xyz, n) >= 0.0)) {
        side = -1.0;
    }
    let sq = sqrt(max(r * r - e * e, 0.0));
    out.found = true;
    out.push = h0 - side * sq;
    return out;
}
