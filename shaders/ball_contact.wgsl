// Collision via explosion (SPEC §4). GPU twin of `crates/sim/src/ball_contact.rs`;
// `bomb.wgsl` is prepended (for `struct Bomb` and `is_inf`).
//
// Spawned bombs must come out in fragment order whatever the scheduling, so one
// contact pass is three dispatches per chunk:
//   1. `count_contacts`: one thread per block decides the contacts of its 8 lanes and
//      stores them as a mask (bits 0–7 contact, bits 8–15 "spawns a bomb"); each
//      workgroup of 64 blocks writes how many bombs it spawns.
//   2. `scan_groups` (spawn_scan.wgsl): exclusive prefix sum of those counts, starting
//      at the current bomb count, which it then advances.
//   3. `scatter_contacts`: one thread per block pushes its contacts out, marks them hit
//      and writes their bombs at its offset, in lane order.
// The decisions are made once (step 1), so steps 1 and 3 can never disagree.
//
// Buffers are the CPU's AoSoA blocks (see rk4_step.wgsl); hit flags are one u32 word
// per block (the CPU's u8, widened).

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

@group(0) @binding(0) var<storage, read> rest: array<f32>;
@group(0) @binding(1) var<storage, read_write> state: array<f32>;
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

fn rest_vertex(b: u32, l: u32, j: u32) -> vec3<f32> {
    let base = b * 72u + 3u * j * 8u + l;
    return vec3<f32>(rest[base], rest[base + 8u], rest[base + 16u]);
}

fn displacement(b: u32, l: u32) -> vec3<f32> {
    let sb = b * 48u + l;
    return vec3<f32>(state[sb], state[sb + 8u], state[sb + 16u]);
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
    let x = displacement(b, l);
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

var<workgroup> wg_spawns: atomic<u32>;

@compute @workgroup_size(64)
fn count_contacts(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let w = wid.y * nwg.x + wid.x;
    let b = w * 64u + lid;
    var mask = 0u;
    if (b < chunk.blocks && step.ball_on != 0u) {
        let hb = hit[b];
        if (hb != 0xffu) {
            for (var l = 0u; l < 8u; l++) {
                if ((hb & (1u << l)) != 0u) {
                    continue;
                }
                let c = fragment_contact(b, l);
                if (c.found) {
                    mask |= 1u << l;
                    if (strength[b * 8u + l] != 0.0) {
                        mask |= 1u << (l + 8u);
                    }
                }
            }
        }
        masks[b] = mask;
    }
    atomicAdd(&wg_spawns, countOneBits(mask >> 8u));
    workgroupBarrier();
    if (lid == 0u && w < chunk.groups) {
        groups[w] = atomicLoad(&wg_spawns);
    }
}

var<workgroup> wg_scan: array<u32, 64>;

@compute @workgroup_size(64)
fn scatter_contacts(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let w = wid.y * nwg.x + wid.x;
    let b = w * 64u + lid;
    let live = b < chunk.blocks && step.ball_on != 0u;
    var mask = 0u;
    if (live) {
        mask = masks[b];
    }
    let mine = countOneBits(mask >> 8u);
    wg_scan[lid] = mine;
    workgroupBarrier();
    for (var off = 1u; off < 64u; off <<= 1u) {
        var add = 0u;
        if (lid >= off) {
            add = wg_scan[lid - off];
        }
        workgroupBarrier();
        wg_scan[lid] += add;
        workgroupBarrier();
    }
    if (!live || mask == 0u || w >= chunk.groups) {
        return;
    }
    var slot = groups[w] + wg_scan[lid] - mine;
    let cap = arrayLength(&bombs);
    for (var l = 0u; l < 8u; l++) {
        if ((mask & (1u << l)) == 0u) {
            continue;
        }
        let c = fragment_contact(b, l);
        let sb = b * 48u + l;
        state[sb] += c.n.x * c.push;
        state[sb + 8u] += c.n.y * c.push;
        state[sb + 16u] += c.n.z * c.push;
        if ((mask & (1u << (l + 8u))) != 0u) {
            let s = strength[b * 8u + l];
            // Past the capacity the count still grows: the host sees it and reports
            // GpuError::SpawnCapacity instead of losing bombs silently.
            if (slot < cap) {
                var bomb: Bomb;
                bomb.ox = c.q.x;
                bomb.oy = c.q.y;
                bomb.oz = c.q.z;
                bomb.start = step.t1;
                bomb.duration = ball.duration;
                bomb.a = ball.a0 / s;
                bomb.b = ball.b0 / s;
                bomb.c = ball.c0 / s;
                bomb.expansion = ball.p0 * s;
                bombs[slot] = bomb;
            }
            slot += 1u;
        }
    }
    hit[b] |= mask & 0xffu;
}
