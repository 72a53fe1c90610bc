// Up to 64 RK4 steps per dispatch over a planned window of bombs (a uniform
// `StepPlan`, planned by the host or by `window_plan`); each fragment stays in
// registers across the steps, its state read once and written once. Twin of
// `rk4_blocks` with its `StageBombs` (crates/sim/src/rk4_window.rs).

import package::shared::bombs_window::{Stage, stage_fade, window_lane};
import package::shared::fragments::{LANES, Lane, Stepped, load_lane_rows, store_lane_rows};
import package::shared::rk4::rk4_stages;
import package::shared::step::{ChunkInfo, WORKGROUP, thread_index};
import package::shared::window::{BOMBS, DYNAMIC_COUNT, Window, load_window, plan};
@if(four_lanes) import package::software::four_lanes::{load_quad, quad_lane, store_quad};

@group(0) @binding(5) var<uniform> chunk: ChunkInfo;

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

// `run.steps` steps of one fragment. Stage times are the CPU's products `s·h` (exact:
// the host keeps step numbers below 2^24 here); step s + 1's first stage time is step
// s's last, so its bombs' fades are reused.
fn window_steps(run: Run, w: Window, f: Lane) -> Stepped {
    var x = f.x;
    var u = f.u;
    var t0 = f32(run.first) * run.h;
    var f0 = stage_fade(w, t0);
    for (var s = 0u; s < run.steps; s++) {
        let t_half = t0 + run.hh;
        let t1 = f32(run.first + s + 1u) * run.h;
        let fh = stage_fade(w, t_half);
        let f1 = stage_fade(w, t1);
        let s0 = Stage(w, run.n, t0, f0, run.lane);
        let sh = Stage(w, run.n, t_half, fh, run.lane);
        let s1 = Stage(w, run.n, t1, f1, run.lane);
        let st = rk4_stages(Lane(f.r0, f.r1, f.r2, x, u), run.h, run.hh, run.h6, s0, sh, s1);
        x = st.x;
        u = st.u;
        t0 = t1;
        f0 = f1;
    }
    return Stepped(x, u);
}

// Thread `t` steps fragment lane `t`. Threads past the chunk's end step a copy of its
// last lane and store nothing.
@if(!four_lanes)
fn window_thread(run: Run, w: Window, t: u32, blocks: u32) {
    let lanes = blocks * LANES;
    let st = window_steps(run, w, load_lane_rows(min(t, max(lanes, 1u) - 1u)));
    if (t < lanes) {
        store_lane_rows(t, st);
    }
}

// Thread `t` steps the four lanes of quad `t` (software variant, `four_lanes`).
@if(four_lanes)
fn window_thread(run: Run, w: Window, t: u32, blocks: u32) {
    let quads = blocks * 2u;
    let qd = load_quad(min(t, max(quads, 1u) - 1u));
    // A loop, not four inlined copies: the driver compiles the steps once.
    var rows: array<vec4<f32>, 6>;
    for (var j = 0u; j < 4u; j++) {
        let st = window_steps(run, w, quad_lane(qd, j));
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
}

@compute @workgroup_size(WORKGROUP)
fn rk4_window(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    // Every uniform is read first, outside any control flow (docs/performance.md);
    // subgroup operations need every invocation too.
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
    window_thread(run, w, thread_index(wid, nwg, lid), blocks);
}
