// The acceleration of SPEC §2. GPU twin of `crates/sim/src/accel.rs`.
//
// WGSL has no #include: the host prepends bomb.wgsl and this file to the kernels that
// use it. The including kernel declares `bombs: array<Bomb>` and provides `bomb_count()`.
// Operations are written in the CPU's order (`accel_block`): each vertex sums its
// bombs' terms `diff * (fade / (d * denom))`, `denom = a*(d*d) + b*d + c`, in bomb
// order; then the three vertex sums are added in vertex order and scaled by 1/3. (The
// loop runs bombs outer with three per-vertex sums, which adds the same numbers in
// the same order, and tests each bomb's activity once.) Summing per vertex first makes
// two identical bombs give exactly twice the push of one (SPEC §3 "sum").

// The f32 nearest 1/3, as the CPU's `1.0 / 3.0`.
const ONE_THIRD: f32 = 0.333333343267;

// One vertex's term `g_k(t, q)` given the bomb's fade and reach (SPEC §2).
fn vertex_term(q: vec3<f32>, o: vec3<f32>, a: f32, b: f32, c: f32, fade: f32, reach: f32, p_inf: bool) -> vec3<f32> {
    let diff = q - o;
    let d = sqrt(diff.x * diff.x + diff.y * diff.y + diff.z * diff.z);
    let denom = a * (d * d) + b * d + c;
    let off = d == 0.0 || (!p_inf && d > reach);
    // d = 0 would divide by zero; its weight is dropped anyway.
    let w = fade / (select(d, 1.0, d == 0.0) * denom);
    return diff * select(w, 0.0, off);
}

// `A_i(t, x_i)` of SPEC §2 for the fragment with rest vertices r0, r1, r2.
fn fragment_acceleration(t: f32, r0: vec3<f32>, r1: vec3<f32>, r2: vec3<f32>, x: vec3<f32>) -> vec3<f32> {
    var p0 = vec3<f32>(0.0);
    var p1 = vec3<f32>(0.0);
    var p2 = vec3<f32>(0.0);
    let q0 = r0 + x;
    let q1 = r1 + x;
    let q2 = r2 + x;
    let n = bomb_count();
    for (var k = 0u; k < n; k++) {
        let bomb = bombs[k];
        let delta = t - bomb.start;
        // Uniform across the dispatch: every thread skips the same bombs.
        if (delta < 0.0 || delta >= bomb.duration) {
            continue;
        }
        let p_inf = is_inf(bomb.expansion);
        let reach = delta * bomb.expansion;
        if (!p_inf && reach == 0.0) {
            continue;
        }
        let fade = 1.0 - delta / bomb.duration;
        let o = vec3<f32>(bomb.ox, bomb.oy, bomb.oz);
        p0 += vertex_term(q0, o, bomb.a, bomb.b, bomb.c, fade, reach, p_inf);
        p1 += vertex_term(q1, o, bomb.a, bomb.b, bomb.c, fade, reach, p_inf);
        p2 += vertex_term(q2, o, bomb.a, bomb.b, bomb.c, fade, reach, p_inf);
    }
    return ((p0 + p1) + p2) * ONE_THIRD;
}
