// Collision via explosion (SPEC §4): what the contact kernels share. GPU twin of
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

import package::shared::bomb::{Bomb, is_inf};
import package::shared::fragments::{rest_vertex, state_rows};
import package::shared::step::{ChunkInfo, StepParams};

// Keep in sync with `BallParams` in crates/gpu/src/layout.rs. `vhat`, `speed` and `k`
// are informational: the kernels read `l` from `strength`.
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
@group(0) @binding(9) var<storage, read> strength: array<f32>;

// glam's operation order, so the CPU and GPU round alike where the compiler lets them.
fn dot3(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return (a.x * b.x) + (a.y * b.y) + (a.z * b.z);
}

fn cross3(a: vec3<f32>, b: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(a.y * b.z - b.y * a.z, a.z * b.x - b.z * a.x, a.x * b.y - b.x * a.y);
}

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

// `closest_point_on_triangle` and `contact` of ball_contact.rs for fragment (b, l).
fn fragment_contact(b: u32, l: u32) -> Contact {
    let r0 = rest_vertex(b, l, 0u);
    let r1 = rest_vertex(b, l, 1u);
    let r2 = rest_vertex(b, l, 2u);
    let n = normalize_or_zero(cross3(r1 - r0, r2 - r0));
    let x = state_rows(b, l, 0u);
    let ta = r0 + x;
    let tb = r1 + x;
    let tc = r2 + x;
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
