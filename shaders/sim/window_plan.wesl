// The plan of one step made on the GPU: twin of `StepPlan::new` (crates/gpu/src/
// plan.rs) for a single step and of `active_bombs` (crates/sim/src/window_plan.rs),
// over every bomb including those the ball spawned, which only the GPU knows.
//
// One thread scans the bombs in order and lists those that push at some stage time of
// the step (active, reach not 0). Then it writes the indirect dispatch arguments of
// every chunk: `rk4_window` over this plan when the list fits a window, else
// `rk4_step` (which reads the bomb buffer itself); the other kernel gets zero
// workgroups. So a ball scene's step costs its active bombs, not all the bombs spawned
// so far, without a round trip to the CPU. From `cull.min_bombs` pushing bombs on, it
// picks `rk4_step_culled` instead and lays out the step's reach grid (`plan_cull`),
// which the fill passes (`cull_fill.wesl`) then fill. Rigid scenes read the same
// arguments for `rigid_window`, `rigid_step` and `rigid_step_culled`.

import package::shared::bomb::{Bomb, Envelope, bomb_envelope, is_inf};
import package::shared::cull::{CULL_ALL, CULL_GRID, CULL_OFF, CullLists, CullParams, bounded3, cell_of, global_at, gridded_at, sphere_ext, spheres_at};
import package::shared::plan::{PLAN_MAX_BOMBS, StepPlan, WindowBomb};
import package::shared::step::{Control, StepParams};

@group(0) @binding(0) var<storage, read> bombs: array<Bomb>;
@group(0) @binding(1) var<storage, read> control: Control;
@group(0) @binding(2) var<uniform> step: StepParams;
@group(0) @binding(3) var<storage, read_write> plan: StepPlan;
// Per chunk c: words 9c..9c+3 dispatch `rk4_window`, 9c+3..9c+6 `rk4_step`,
// 9c+6..9c+9 `rk4_step_culled` (or their rigid twins). Keep in sync with `ARGS_PER_CHUNK` in
// crates/gpu/src/simulation/window.rs.
@group(0) @binding(4) var<storage, read_write> args: array<u32>;
// Per chunk: the 2D workgroup counts of `rk4_window` (xy) and of `rk4_step` (zw).
@group(0) @binding(5) var<storage, read> dims: array<vec4<u32>>;
@group(0) @binding(6) var<uniform> cull: CullParams;
@group(0) @binding(7) var<storage, read_write> lists: CullLists;

// The envelope of `bomb` at time `t` (`pushes`: `pushes_during` in plan.rs).
fn envelope_at(bomb: Bomb, t: f32) -> Envelope {
    return bomb_envelope(bomb.start, bomb.duration, bomb.expansion, t);
}

// The largest reach of `bomb` at the stage times where it pushes.
fn step_reach(bomb: Bomb) -> f32 {
    var r = 0.0;
    for (var i = 0u; i < 3u; i++) {
        let t = select(select(step.t1, step.t_half, i == 1u), step.t0, i == 0u);
        let env = envelope_at(bomb, t);
        if (env.pushes) {
            r = max(r, env.limit);
        }
    }
    return r;
}

@compute @workgroup_size(1)
fn window_plan() {
    let n = min(control.bomb_count, arrayLength(&bombs));
    let listing = cull.min_bombs != 0xffffffffu;
    let capacity = cull.capacity;
    let spheres = spheres_at(capacity);
    var count = 0u;
    for (var k = 0u; k < n; k++) {
        let b = bombs[k];
        if (!(envelope_at(b, step.t0).pushes || envelope_at(b, step.t_half).pushes || envelope_at(b, step.t1).pushes)) {
            continue;
        }
        if (count < PLAN_MAX_BOMBS) {
            plan.bombs[count] = WindowBomb(
                vec4<f32>(b.ox, b.oy, b.oz, b.start),
                vec4<f32>(b.duration, b.a, b.b, b.c),
                vec4<f32>(b.expansion, 0.0, 0.0, 0.0),
            );
        }
        if (listing && count < capacity) {
            lists.items[count] = k;
            let at = spheres + 4u * count;
            lists.items[at] = bitcast<u32>(b.ox);
            lists.items[at + 1u] = bitcast<u32>(b.oy);
            lists.items[at + 2u] = bitcast<u32>(b.oz);
            // Infinite reach (p = ∞, or δ·p overflowing) marks a global bomb. `|p|` is
            // +∞ there: Tint (the browser's WebGPU) rejects a constant infinity.
            let r = select(step_reach(b), abs(b.expansion), is_inf(b.expansion));
            lists.items[at + 3u] = bitcast<u32>(r);
        }
        count += 1u;
    }
    let culled = listing && count >= cull.min_bombs && count <= capacity;
    lists.mode = CULL_OFF;
    if (culled) {
        plan_cull(count);
    }
    let fits = count <= PLAN_MAX_BOMBS;
    plan.first_step = step.step_index;
    plan.steps = 1u;
    plan.h = step.h;
    plan.hh = step.hh;
    plan.h6 = step.h6;
    plan.count = min(count, PLAN_MAX_BOMBS);
    let fused = select(0u, 1u, fits && !culled);
    let plain = select(0u, 1u, !fits && !culled);
    let sparse = select(0u, 1u, culled);
    for (var c = 0u; c < arrayLength(&dims); c++) {
        let d = dims[c];
        args[9u * c] = d.x * fused;
        args[9u * c + 1u] = d.y;
        args[9u * c + 2u] = 1u;
        args[9u * c + 3u] = d.z * plain;
        args[9u * c + 4u] = d.w;
        args[9u * c + 5u] = 1u;
        args[9u * c + 6u] = d.z * sparse;
        args[9u * c + 7u] = d.w;
        args[9u * c + 8u] = 1u;
    }
}

// Cell size over the mean of `R + M`: smaller cells fit the spheres closer (the
// cells a sphere misses are left out) but hold more entries
// (docs/performance-culling.md).
const CELL_SCALE: f32 = 0.5;

// A sphere of the spheres region: centre and reach.
fn sphere(p: u32) -> vec4<f32> {
    let at = spheres_at(cull.capacity) + 4u * p;
    return vec4<f32>(
        bitcast<f32>(lists.items[at]),
        bitcast<f32>(lists.items[at + 1u]),
        bitcast<f32>(lists.items[at + 2u]),
        bitcast<f32>(lists.items[at + 3u]),
    );
}

// Lays out the reach grid of the `count` pushing bombs listed: the global and gridded
// lists, the cell size (the mean reach plus the margin, like the CPU's mean radius),
// the corner and the cells per axis (at most `max_cells`), and the mode: `CULL_ALL`
// where the cell entries would not fit.
fn plan_cull(count: u32) {
    let capacity = cull.capacity;
    let m = cull.margin;
    // The mean reach of the bombs that may be gridded.
    var sum = 0.0;
    var finite = 0u;
    for (var p = 0u; p < count; p++) {
        let s = sphere(p);
        if (bounded3(s.xyz) && bounded3(vec3<f32>(s.w))) {
            sum += s.w;
            finite += 1u;
        }
    }
    let mean = sum / f32(max(finite, 1u)) + m;
    var cell = mean * CELL_SCALE;
    // Spheres `cull.wide` times the mean `R + M` or more (and unbounded ones) go to the
    // global list.
    var global = 0u;
    var gridded = 0u;
    var lo = vec3<f32>(3.0e38);
    var hi = vec3<f32>(-3.0e38);
    for (var p = 0u; p < count; p++) {
        let s = sphere(p);
        let ext = sphere_ext(s.xyz, s.w, m);
        let keep = bounded3(s.xyz) && bounded3(vec3<f32>(ext)) && ext < mean * cull.wide;
        if (keep) {
            lists.items[gridded_at(capacity) + gridded] = p;
            lo = min(lo, s.xyz - ext);
            hi = max(hi, s.xyz + ext);
            gridded += 1u;
        } else {
            lists.items[global_at(capacity) + global] = p;
            global += 1u;
        }
    }
    if (gridded == 0u) {
        lo = vec3<f32>(0.0);
        hi = vec3<f32>(0.0);
    }
    // Grow the cells until the grid fits `max_cells`.
    var dims = vec3<u32>(1u);
    for (var tries = 0u; tries < 64u; tries++) {
        let span = floor((hi - lo) * (1.0 / cell));
        let cells = (span.x + 1.0) * (span.y + 1.0) * (span.z + 1.0);
        if (cells <= f32(cull.max_cells)) {
            dims = vec3<u32>(span) + vec3<u32>(1u);
            break;
        }
        cell *= 2.0;
    }
    let inv_cell = 1.0 / cell;
    // The entries the cells will hold.
    var entries = 0u;
    for (var j = 0u; j < gridded; j++) {
        let s = sphere(lists.items[gridded_at(capacity) + j]);
        let ext = sphere_ext(s.xyz, s.w, m);
        let a = cell_of(s.xyz - ext, lo, inv_cell, dims);
        let b = cell_of(s.xyz + ext, lo, inv_cell, dims);
        let e = b - a + vec3<u32>(1u);
        entries = min(entries + e.x * e.y * e.z, 0xfffffffu);
    }
    // Every cell lists the global bombs too.
    let total = f32(entries) + f32(global) * f32(dims.x * dims.y * dims.z);
    lists.corner = lo;
    lists.inv_cell = inv_cell;
    lists.dims = dims;
    lists.pushing = count;
    lists.global = global;
    lists.gridded = gridded;
    lists.cells = dims.x * dims.y * dims.z;
    lists.margin = m;
    lists.capacity = capacity;
    let fits = total <= f32(cull.max_entries);
    lists.mode = select(CULL_ALL, CULL_GRID, fits);
    lists.fallbacks += select(1u, 0u, fits);
}
