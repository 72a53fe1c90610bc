// Classical RK4 steps per fragment (SPEC §3). GPU twin of `crates/sim/src/rk4_step.rs`;
// `bomb.wgsl`, `accel.wgsl` and `plan.wgsl` are prepended. Two entry points:
// - `rk4_step`: one step, bombs read from the bomb buffer and tested for activity in
//   the kernel (twin of `rk4_fragment`). Used when the GPU may have spawned bombs that
//   the host does not know (ball scenes), or too many bombs are active at once.
// - `rk4_steps`: up to 64 steps per dispatch over a window of bombs in a uniform
//   `StepPlan` (twin of `rk4_blocks` with its `StageBombs`), planned by the host or by
//   `window_plan.wgsl`. Four lanes of a block per thread; each fragment stays in
//   registers across the steps. `window_sum.wgsl` or `window_sum_subgroup.wgsl` is
//   appended (the sums of windows whose count is read at run time).
//
// Buffers are the CPU's AoSoA blocks unchanged: keep in sync with
// `exploder_sim::fragments::{RestBlock, StateBlock}`. Fragment i of a chunk is block
// i / 8, lane i % 8; RestBlock = 9 rows (r0.xyz, r1.xyz, r2.xyz) × 8 lanes (72 f32),
// StateBlock = x rows then u rows, 3 × 8 each (48 f32).

@group(0) @binding(0) var<storage, read> rest: array<f32>;
@group(0) @binding(1) var<storage, read_write> state: array<f32>;
@group(0) @binding(2) var<storage, read> bombs: array<Bomb>;
@group(0) @binding(3) var<storage, read> control: Control;
@group(0) @binding(4) var<uniform> step: StepParams;
@group(0) @binding(5) var<uniform> chunk: ChunkInfo;

// Bombs of the window when the pipeline is specialised to a count (the window is then
// written out slot by slot and copied to registers before the steps, see
// `load_window`: software drivers fetch a uniform inside a loop lane by lane);
// `DYNAMIC_COUNT` reads `plan.count` instead.
override BOMBS: u32 = 0u;
override DYNAMIC_COUNT: bool = true;

@group(0) @binding(6) var<uniform> plan: StepPlan;

fn bomb_count() -> u32 {
    return min(control.bomb_count, arrayLength(&bombs));
}

fn rest_vertex(b: u32, l: u32, j: u32) -> vec3<f32> {
    let base = b * 72u + 3u * j * 8u + l;
    return vec3<f32>(rest[base], rest[base + 8u], rest[base + 16u]);
}

// Row `row` (0: x, 3: u) of lane `l` of state block `b`, as a vector.
fn state_rows(b: u32, l: u32, row: u32) -> vec3<f32> {
    let base = b * 48u + row * 8u + l;
    return vec3<f32>(state[base], state[base + 8u], state[base + 16u]);
}

// One fragment lane of the chunk: its rest vertices and state.
struct Lane {
    r0: vec3<f32>,
    r1: vec3<f32>,
    r2: vec3<f32>,
    x: vec3<f32>,
    u: vec3<f32>,
}

fn load_lane(i: u32) -> Lane {
    let b = i / 8u;
    let l = i % 8u;
    return Lane(
        rest_vertex(b, l, 0u),
        rest_vertex(b, l, 1u),
        rest_vertex(b, l, 2u),
        state_rows(b, l, 0u),
        state_rows(b, l, 3u),
    );
}

// Writes the state of fragment lane `i`.
fn store_state(i: u32, x: vec3<f32>, u: vec3<f32>) {
    let sb = (i / 8u) * 48u + i % 8u;
    state[sb] = x.x;
    state[sb + 8u] = x.y;
    state[sb + 16u] = x.z;
    state[sb + 24u] = u.x;
    state[sb + 32u] = u.y;
    state[sb + 40u] = u.z;
}

// The fragment lane of this thread; large dispatches are 2D (x × y workgroups of 64)
// to respect max_compute_workgroups_per_dimension.
fn lane_index(wid: vec3<u32>, nwg: vec3<u32>, lid: u32) -> u32 {
    return (wid.y * nwg.x + wid.x) * 64u + lid;
}

// One step per thread (one fragment lane), 64 threads per workgroup.
@compute @workgroup_size(64)
fn rk4_step(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    // Uniforms first, outside control flow (see `rk4_steps`).
    let h = step.h;
    let hh = step.hh;
    let h6 = step.h6;
    let t0 = step.t0;
    let t_half = step.t_half;
    let t1 = step.t1;
    let lanes = chunk.blocks * 8u;
    let i = lane_index(wid, nwg, lid);
    let f = load_lane(min(i, max(lanes, 1u) - 1u));
    let r0 = f.r0;
    let r1 = f.r1;
    let r2 = f.r2;
    let x = f.x;
    let u = f.u;

    let k1x = u;
    let k1u = fragment_acceleration(t0, r0, r1, r2, x);
    let k2x = u + k1u * hh;
    let k2u = fragment_acceleration(t_half, r0, r1, r2, x + k1x * hh);
    let k3x = u + k2u * hh;
    let k3u = fragment_acceleration(t_half, r0, r1, r2, x + k2x * hh);
    let k4x = u + k3u * h;
    let k4u = fragment_acceleration(t1, r0, r1, r2, x + k3x * h);
    let x1 = x + (k1x + k2x * 2.0 + k3x * 2.0 + k4x) * h6;
    let u1 = u + (k1u + k2u * 2.0 + k3u * 2.0 + k4u) * h6;
    if (i < lanes) {
        store_state(i, x1, u1);
    }
}

// The largest f32: the reach limit of a bomb with `p = +inf` (every finite distance).
const EVERYWHERE: f32 = 3.40282347e38;

// Fade `1 − δ/ε` (0 while the bomb is not active at `t`) and reach limit (`δ·p`, or
// `EVERYWHERE` for `p = +inf`) of a bomb.
fn bomb_fade(bomb: WindowBomb, t: f32) -> vec2<f32> {
    let duration = bomb.duration_abc.x;
    let delta = t - bomb.origin_start.w;
    let on = delta >= 0.0 && delta < duration;
    let p = bomb.expansion.x;
    return vec2<f32>(select(0.0, 1.0 - delta / duration, on), select(delta * p, EVERYWHERE, is_inf(p)));
}

// `g_k(t, q)` of one vertex as the CPU's block loop computes it: `diff · fade/(d·denom)`
// where `0 < d ≤ limit`, else 0 (`keep_where_in`, crates/sim/src/lanes.rs).
fn window_term(q: vec3<f32>, o: vec3<f32>, a: f32, b: f32, c: f32, fade: f32, limit: f32) -> vec3<f32> {
    let diff = q - o;
    let d = sqrt(diff.x * diff.x + diff.y * diff.y + diff.z * diff.z);
    let denom = a * (d * d) + b * d + c;
    let w = fade / (d * denom);
    return diff * select(0.0, w, d > 0.0 && d <= limit);
}

// The window's bombs read once per thread before the steps. Software drivers fetch a
// uniform field lane by lane when they cannot prove the offset uniform, so fields read
// inside the step loop cost a gather each time; local copies live in registers.
// Keep the length in sync with `UNROLLED_MAX` in crates/gpu/src/plan.rs.
struct Window {
    bombs: array<WindowBomb, 16>,
}

// The window's slots are written out one by one, each indexed by a literal and kept
// by `BOMBS > k` (folded away per pipeline; the dynamic pipeline has BOMBS = 0), never
// by a loop counter: lavapipe unrolled `for k < BOMBS` up to 6 bombs but not at 7 or
// 8, and a rolled loop indexes these arrays at run time, which keeps them in scratch
// memory lane by lane — 60 times slower. (Helpers taking the window by value and a
// slot index compiled 5 times slower: every call copied the whole window.)
fn load_window() -> Window {
    var w: Window;
    if (BOMBS > 0u) { w.bombs[0] = plan.bombs[0]; }
    if (BOMBS > 1u) { w.bombs[1] = plan.bombs[1]; }
    if (BOMBS > 2u) { w.bombs[2] = plan.bombs[2]; }
    if (BOMBS > 3u) { w.bombs[3] = plan.bombs[3]; }
    if (BOMBS > 4u) { w.bombs[4] = plan.bombs[4]; }
    if (BOMBS > 5u) { w.bombs[5] = plan.bombs[5]; }
    if (BOMBS > 6u) { w.bombs[6] = plan.bombs[6]; }
    if (BOMBS > 7u) { w.bombs[7] = plan.bombs[7]; }
    if (BOMBS > 8u) { w.bombs[8] = plan.bombs[8]; }
    if (BOMBS > 9u) { w.bombs[9] = plan.bombs[9]; }
    if (BOMBS > 10u) { w.bombs[10] = plan.bombs[10]; }
    if (BOMBS > 11u) { w.bombs[11] = plan.bombs[11]; }
    if (BOMBS > 12u) { w.bombs[12] = plan.bombs[12]; }
    if (BOMBS > 13u) { w.bombs[13] = plan.bombs[13]; }
    if (BOMBS > 14u) { w.bombs[14] = plan.bombs[14]; }
    if (BOMBS > 15u) { w.bombs[15] = plan.bombs[15]; }
    return w;
}

// Fades and reaches (`bomb_fade`) of an unrolled window's bombs at one stage time:
// computed once per time and reused by the stages that share it (a division per bomb
// saved each time). Keep the length in sync with `UNROLLED_MAX` in crates/gpu/src/plan.rs.
struct StageFade {
    slots: array<vec2<f32>, 16>,
}

fn stage_fade(w: Window, t: f32) -> StageFade {
    var f: StageFade;
    if (BOMBS > 0u) { f.slots[0] = bomb_fade(w.bombs[0], t); }
    if (BOMBS > 1u) { f.slots[1] = bomb_fade(w.bombs[1], t); }
    if (BOMBS > 2u) { f.slots[2] = bomb_fade(w.bombs[2], t); }
    if (BOMBS > 3u) { f.slots[3] = bomb_fade(w.bombs[3], t); }
    if (BOMBS > 4u) { f.slots[4] = bomb_fade(w.bombs[4], t); }
    if (BOMBS > 5u) { f.slots[5] = bomb_fade(w.bombs[5], t); }
    if (BOMBS > 6u) { f.slots[6] = bomb_fade(w.bombs[6], t); }
    if (BOMBS > 7u) { f.slots[7] = bomb_fade(w.bombs[7], t); }
    if (BOMBS > 8u) { f.slots[8] = bomb_fade(w.bombs[8], t); }
    if (BOMBS > 9u) { f.slots[9] = bomb_fade(w.bombs[9], t); }
    if (BOMBS > 10u) { f.slots[10] = bomb_fade(w.bombs[10], t); }
    if (BOMBS > 11u) { f.slots[11] = bomb_fade(w.bombs[11], t); }
    if (BOMBS > 12u) { f.slots[12] = bomb_fade(w.bombs[12], t); }
    if (BOMBS > 13u) { f.slots[13] = bomb_fade(w.bombs[13], t); }
    if (BOMBS > 14u) { f.slots[14] = bomb_fade(w.bombs[14], t); }
    if (BOMBS > 15u) { f.slots[15] = bomb_fade(w.bombs[15], t); }
    return f;
}

// The three per-vertex sums of a window (`accel_block`'s `p0`, `p1`, `p2`).
struct WindowSums {
    p0: vec3<f32>,
    p1: vec3<f32>,
    p2: vec3<f32>,
}

// `s` plus one bomb's terms at the three vertices.
fn add_bomb(s: WindowSums, q0: vec3<f32>, q1: vec3<f32>, q2: vec3<f32>, o: vec3<f32>, a: f32, b: f32, c: f32, fade: f32, limit: f32) -> WindowSums {
    return WindowSums(
        s.p0 + window_term(q0, o, a, b, c, fade, limit),
        s.p1 + window_term(q1, o, a, b, c, fade, limit),
        s.p2 + window_term(q2, o, a, b, c, fade, limit),
    );
}

// `s` plus the terms of an unrolled window's bomb with fade and reach `fl`.
fn add_slot(s: WindowSums, q0: vec3<f32>, q1: vec3<f32>, q2: vec3<f32>, bomb: WindowBomb, fl: vec2<f32>) -> WindowSums {
    let d = bomb.duration_abc;
    return add_bomb(s, q0, q1, q2, bomb.origin_start.xyz, d.y, d.z, d.w, fl.x, fl.y);
}

// `A_i(t)` from the window's bombs: twin of `accel_block` (crates/sim/src/accel.rs)
// with `active_bombs` done per lane. A bomb that is not active at `t` (or whose reach
// is still 0) gets fade 0 or weight 0: it adds ±0, which leaves every sum's bits as if
// it had been skipped (a sum that starts at +0 is never −0), so the sums are the
// CPU's. Unrolled windows use `w` and `st`, the fades of `t`, in window order; dynamic
// ones sum the plan's first `n` bombs in `dynamic_window_sums` (window_sum.wgsl, or
// its subgroup variant window_sum_subgroup.wgsl), which gets this lane's `lane`.
fn window_acceleration(w: Window, n: u32, t: f32, st: StageFade, r0: vec3<f32>, r1: vec3<f32>, r2: vec3<f32>, x: vec3<f32>, lane: u32) -> vec3<f32> {
    let q0 = r0 + x;
    let q1 = r1 + x;
    let q2 = r2 + x;
    var s = WindowSums(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0));
    if (DYNAMIC_COUNT) {
        s = dynamic_window_sums(n, t, q0, q1, q2, lane);
    } else {
        if (BOMBS > 0u) { s = add_slot(s, q0, q1, q2, w.bombs[0], st.slots[0]); }
        if (BOMBS > 1u) { s = add_slot(s, q0, q1, q2, w.bombs[1], st.slots[1]); }
        if (BOMBS > 2u) { s = add_slot(s, q0, q1, q2, w.bombs[2], st.slots[2]); }
        if (BOMBS > 3u) { s = add_slot(s, q0, q1, q2, w.bombs[3], st.slots[3]); }
        if (BOMBS > 4u) { s = add_slot(s, q0, q1, q2, w.bombs[4], st.slots[4]); }
        if (BOMBS > 5u) { s = add_slot(s, q0, q1, q2, w.bombs[5], st.slots[5]); }
        if (BOMBS > 6u) { s = add_slot(s, q0, q1, q2, w.bombs[6], st.slots[6]); }
        if (BOMBS > 7u) { s = add_slot(s, q0, q1, q2, w.bombs[7], st.slots[7]); }
        if (BOMBS > 8u) { s = add_slot(s, q0, q1, q2, w.bombs[8], st.slots[8]); }
        if (BOMBS > 9u) { s = add_slot(s, q0, q1, q2, w.bombs[9], st.slots[9]); }
        if (BOMBS > 10u) { s = add_slot(s, q0, q1, q2, w.bombs[10], st.slots[10]); }
        if (BOMBS > 11u) { s = add_slot(s, q0, q1, q2, w.bombs[11], st.slots[11]); }
        if (BOMBS > 12u) { s = add_slot(s, q0, q1, q2, w.bombs[12], st.slots[12]); }
        if (BOMBS > 13u) { s = add_slot(s, q0, q1, q2, w.bombs[13], st.slots[13]); }
        if (BOMBS > 14u) { s = add_slot(s, q0, q1, q2, w.bombs[14], st.slots[14]); }
        if (BOMBS > 15u) { s = add_slot(s, q0, q1, q2, w.bombs[15], st.slots[15]); }
    }
    return ((s.p0 + s.p1) + s.p2) * ONE_THIRD;
}

// `rk4_steps` reads whole block rows: four lanes of a block (a "quad") per thread, one
// vec4 per row, so a fragment costs a quarter of the loads and stores (lavapipe loops
// over the lanes for every load, whatever its width). The same buffers as `rest` and
// `state`, seen as vec4s: a block is 18 and 12 of them.
@group(0) @binding(0) var<storage, read> rest_quads: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read_write> state_quads: array<vec4<f32>>;

// Rows 0–8 rest (r0.xyz, r1.xyz, r2.xyz), 9–14 state (x.xyz, u.xyz) of quad `q`:
// lanes 4·(q % 2) … +3 of block q / 2.
struct Quad {
    rows: array<vec4<f32>, 15>,
}

fn load_quad(q: u32) -> Quad {
    let b = q / 2u;
    let half = q % 2u;
    var out: Quad;
    for (var r = 0u; r < 9u; r++) {
        out.rows[r] = rest_quads[b * 18u + r * 2u + half];
    }
    for (var r = 0u; r < 6u; r++) {
        out.rows[9u + r] = state_quads[b * 12u + r * 2u + half];
    }
    return out;
}

// Lane `j` (0–3) of a quad.
fn quad_lane(qd: Quad, j: u32) -> Lane {
    return Lane(
        vec3<f32>(qd.rows[0][j], qd.rows[1][j], qd.rows[2][j]),
        vec3<f32>(qd.rows[3][j], qd.rows[4][j], qd.rows[5][j]),
        vec3<f32>(qd.rows[6][j], qd.rows[7][j], qd.rows[8][j]),
        vec3<f32>(qd.rows[9][j], qd.rows[10][j], qd.rows[11][j]),
        vec3<f32>(qd.rows[12][j], qd.rows[13][j], qd.rows[14][j]),
    );
}

// A fragment's state after the steps.
struct Stepped {
    x: vec3<f32>,
    u: vec3<f32>,
}

// Writes the state of quad `q`: `rows` as `Quad`'s rows 9–14.
fn store_quad(q: u32, rows: array<vec4<f32>, 6>) {
    let at = (q / 2u) * 12u + q % 2u;
    for (var r = 0u; r < 6u; r++) {
        state_quads[at + r * 2u] = rows[r];
    }
}

// What the steps read from uniforms: read once, before any branch.
struct Run {
    h: f32,
    hh: f32,
    h6: f32,
    first: u32,
    steps: u32,
    n: u32,
    lane: u32,
}

// `run.steps` steps of one fragment (twin of `rk4_blocks`), in registers throughout.
// Stage times are the CPU's products `s·h` (exact: the host keeps step numbers below
// 2^24 here).
fn fused_steps(run: Run, w: Window, f: Lane) -> Stepped {
    let r0 = f.r0;
    let r1 = f.r1;
    let r2 = f.r2;
    var x = f.x;
    var u = f.u;
    let h = run.h;
    let hh = run.hh;
    let n = run.n;
    let lane = run.lane;
    // Step s + 1's first stage time is step s's last: (s + 1)·h, the same product.
    var t0 = f32(run.first) * h;
    var f0 = stage_fade(w, t0);
    for (var s = 0u; s < run.steps; s++) {
        let t_half = t0 + hh;
        let t1 = f32(run.first + s + 1u) * h;
        let fh = stage_fade(w, t_half);
        let f1 = stage_fade(w, t1);
        let k1x = u;
        let k1u = window_acceleration(w, n, t0, f0, r0, r1, r2, x, lane);
        let k2x = u + k1u * hh;
        let k2u = window_acceleration(w, n, t_half, fh, r0, r1, r2, x + k1x * hh, lane);
        let k3x = u + k2u * hh;
        let k3u = window_acceleration(w, n, t_half, fh, r0, r1, r2, x + k2x * hh, lane);
        let k4x = u + k3u * h;
        let k4u = window_acceleration(w, n, t1, f1, r0, r1, r2, x + k3x * h, lane);
        x = x + (k1x + k2x * 2.0 + k3x * 2.0 + k4x) * run.h6;
        u = u + (k1u + k2u * 2.0 + k3u * 2.0 + k4u) * run.h6;
        t0 = t1;
        f0 = f1;
    }
    return Stepped(x, u);
}

// Fragment lane `i` of the chunk, read through the row view (`rk4_steps` on GPUs).
// `rk4_step` keeps its scalar `load_lane`: on lavapipe this view's dynamic component
// pick made the one-step kernel ~15 % slower (1M fragments, 11.0 M → 9.3 M).
fn load_lane_rows(i: u32) -> Lane {
    let b = i / 8u;
    let half = (i % 8u) / 4u;
    let c = i % 4u;
    var v: array<f32, 15>;
    for (var r = 0u; r < 9u; r++) {
        v[r] = rest_quads[b * 18u + r * 2u + half][c];
    }
    for (var r = 0u; r < 6u; r++) {
        v[9u + r] = state_quads[b * 12u + r * 2u + half][c];
    }
    return Lane(
        vec3<f32>(v[0], v[1], v[2]),
        vec3<f32>(v[3], v[4], v[5]),
        vec3<f32>(v[6], v[7], v[8]),
        vec3<f32>(v[9], v[10], v[11]),
        vec3<f32>(v[12], v[13], v[14]),
    );
}

// Writes the state of fragment lane `i` through the row view.
fn store_lane_rows(i: u32, st: Stepped) {
    let at = (i / 8u) * 12u + ((i % 8u) / 4u);
    let c = i % 4u;
    state_quads[at][c] = st.x.x;
    state_quads[at + 2u][c] = st.x.y;
    state_quads[at + 4u][c] = st.x.z;
    state_quads[at + 6u][c] = st.u.x;
    state_quads[at + 8u][c] = st.u.y;
    state_quads[at + 10u][c] = st.u.z;
}

// Four lanes per thread (`true`, software adapters: a load costs a loop over the SIMD
// lanes whatever its width, so a row is read once for four fragments) or one (GPUs:
// fewer live registers, the loads coalesce anyway). Keep in sync with
// `Kernels::four_lanes` (crates/gpu/src/kernels.rs), which sizes the dispatch.
override FOUR_LANES: bool = true;

// `plan.steps` steps of four fragments (one quad) or one fragment per thread, 64
// threads per workgroup (2D for large chunks, like `rk4_step`). State is read once and
// written once.
@compute @workgroup_size(64)
fn rk4_steps(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    // Every uniform is read first, outside any control flow: after a branch (even the
    // bounds test) lavapipe fetches uniforms lane by lane, a gather each. Subgroup
    // operations too need every invocation.
    let run = Run(
        plan.h,
        plan.hh,
        plan.h6,
        plan.first_step,
        plan.steps,
        select(BOMBS, plan.count, DYNAMIC_COUNT),
        window_lane(),
    );
    let w = load_window();
    let blocks = chunk.blocks;
    // Threads past the chunk's end compute a copy of its last quad (lane) and store
    // nothing.
    let t = lane_index(wid, nwg, lid);
    if (FOUR_LANES) {
        let quads = blocks * 2u;
        let qd = load_quad(min(t, max(quads, 1u) - 1u));
        // A loop, not four inlined copies: the driver compiles the steps once.
        var rows: array<vec4<f32>, 6>;
        for (var j = 0u; j < 4u; j++) {
            let st = fused_steps(run, w, quad_lane(qd, j));
            rows[0][j] = st.x.x;
            rows[1][j] = st.x.y;
            rows[2][j] = st.x.z;
            rows[3][j] = st.u.x;
            rows[4][j] = st.u.y;
            rows[5][j] = st.u.z;
        }
        if (t < quads) {
            store_quad(t, rows);
        }
    } else {
        let lanes = blocks * 8u;
        let st = fused_steps(run, w, load_lane_rows(min(t, max(lanes, 1u) - 1u)));
        if (t < lanes) {
            store_lane_rows(t, st);
        }
    }
}
