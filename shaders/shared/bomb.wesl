// The bomb of docs/model.md §2: its record and its one term `g_k`. GPU twin of `Bomb`
// (crates/sim/src/bomb.rs) and `bomb_acceleration` (crates/sim/src/forces.rs).

// Keep in sync with `exploder_sim::Bomb` (crates/sim/src/bomb.rs): nine f32, 36 bytes,
// in this order.
struct Bomb {
    ox: f32,
    oy: f32,
    oz: f32,
    start: f32,
    duration: f32,
    a: f32,
    b: f32,
    c: f32,
    expansion: f32,
}

// `p = +inf` is tested on the bits: shader compilers may assume floats are finite.
fn is_inf(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7fffffffu) == 0x7f800000u;
}

// The largest f32: the reach limit of a bomb with `p = +inf` (every finite distance).
// Its exact value: the linker prints literals in full, and Tint (the browser's WebGPU)
// rejects a literal above it even where it rounds to it.
const EVERYWHERE: f32 = 3.4028234663852886e38;

// The reach limit of a bomb of expansion `p` at age `delta`: `delta·p`, or EVERYWHERE.
fn reach_limit(delta: f32, p: f32) -> f32 {
    return select(delta * p, EVERYWHERE, is_inf(p));
}

// A bomb's envelope at time `t` (docs/model.md §2), `δ = t − t_k`: `on` (active) while
// `0 ≤ δ < ε`, `pushes` while also its reach is not 0 (`p = ∞` or `δ·p ≠ 0`), the
// `fade` `1 − δ/ε` and the reach `limit`. Written once for the bomb buffer's sums, the
// window's fades and the GPU's plan. `δ` is never NaN (start and `ε` are finite,
// docs/model.md §6), so `!on` is exactly `δ < 0 || δ ≥ ε`.
struct Envelope {
    on: bool,
    pushes: bool,
    fade: f32,
    limit: f32,
}

fn bomb_envelope(start: f32, duration: f32, p: f32, t: f32) -> Envelope {
    let delta = t - start;
    let on = delta >= 0.0 && delta < duration;
    let pushes = on && (is_inf(p) || delta * p != 0.0);
    return Envelope(on, pushes, 1.0 - delta / duration, reach_limit(delta, p));
}

// `g_k(t, q)` at one vertex: `diff · fade/(d·denom)`, `denom = a·d² + b·d + c`, where
// `0 < d ≤ limit`, else 0 (`keep_where_in`, crates/sim/src/lanes.rs). A bomb that does
// not push (fade 0, or skipped) adds ±0, which leaves a sum's bits unchanged.
fn bomb_term(q: vec3<f32>, o: vec3<f32>, a: f32, b: f32, c: f32, fade: f32, limit: f32) -> vec3<f32> {
    let diff = q - o;
    let d = sqrt(diff.x * diff.x + diff.y * diff.y + diff.z * diff.z);
    let denom = a * (d * d) + b * d + c;
    let w = fade / (d * denom);
    return diff * select(0.0, w, d > 0.0 && d <= limit);
}

// The per-vertex sums `G_i0`, `G_i1`, `G_i2` of a fragment (docs/model.md §2: the terms at its
// vertices q0, q1, q2, summed in bomb order; `forces::bomb_sums_block` on the CPU).
struct VertexSums {
    g0: vec3<f32>,
    g1: vec3<f32>,
    g2: vec3<f32>,
}

// `s` plus one bomb's terms at the three vertices.
fn add_bomb(s: VertexSums, q0: vec3<f32>, q1: vec3<f32>, q2: vec3<f32>, o: vec3<f32>, a: f32, b: f32, c: f32, fade: f32, limit: f32) -> VertexSums {
    return VertexSums(
        s.g0 + bomb_term(q0, o, a, b, c, fade, limit),
        s.g1 + bomb_term(q1, o, a, b, c, fade, limit),
        s.g2 + bomb_term(q2, o, a, b, c, fade, limit),
    );
}
