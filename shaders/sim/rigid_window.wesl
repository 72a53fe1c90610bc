// Up to 64 rigid RK4 steps per dispatch over a planned window of bombs (the `StepPlan`
// of `rk4_window`), with the ground contact of docs/model.md §5.5 after each step, the fragment
// in registers throughout: its state read once and written once. WESL feature
// `rotation`. Twin of crates/sim/src/rigid_window.rs.

import package::shared::bombs_window::{Stage, stage_fade, window_lane};
import package::shared::fragments::{LANES, load_body, load_lane};
import package::shared::ground::touch_ground;
import package::shared::physics::{PhysicsParams, physics};
import package::shared::pose::Placed;
import package::shared::rigid::{Body, Rigid, Whole, body_of, load_rigid, place, rigid_stages, rigid_stages_at, store_rigid};
import package::shared::step::{ChunkInfo, WORKGROUP, thread_index};
import package::shared::window::{BOMBS, DYNAMIC_COUNT, Window, load_window, plan};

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
    whole: Whole,
    // Ground contact after each step (`PhysicsParams::window_ground`).
    ground: bool,
    ph: PhysicsParams,
}

// `run.steps` steps of one fragment, stage times as in `rk4_window`.
@if(!subgroup_sums)
fn rigid_steps(run: Run, w: Window, b: Body, start: Rigid) -> Rigid {
    var y = start;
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
        y = rigid_stages(b, run.whole, y, run.h, run.hh, run.h6, s0, sh, s1);
        if (run.ground) {
            y = touch_ground(b, y, run.ph);
        }
        t0 = t1;
        f0 = f1;
    }
    return y;
}

// Software variant (`subgroup_sums`, crates/gpu/src/variant.rs): the same steps, the
// ground contact only after a step where a vertex of some fragment in the subgroup may
// be below the plane. CPU drivers run both sides of every branch under a mask and jump
// only at the end of a loop, so the contact runs outside the inner loop, which the
// whole subgroup leaves together (`subgroupAny`). Stage 1 reuses the placement of the test.
// Same bits as the plain kernel: a skipped contact would have returned `y` unchanged.
@if(subgroup_sums)
fn rigid_steps(run: Run, w: Window, b: Body, start: Rigid) -> Rigid {
    var y = start;
    var p = place(b, y);
    var t0 = f32(run.first) * run.h;
    var f0 = stage_fade(w, t0);
    var s = 0u;
    loop {
        if (s >= run.steps) {
            break;
        }
        loop {
            let t_half = t0 + run.hh;
            let t1 = f32(run.first + s + 1u) * run.h;
            let fh = stage_fade(w, t_half);
            let f1 = stage_fade(w, t1);
            let s0 = Stage(w, run.n, t0, f0, run.lane);
            let sh = Stage(w, run.n, t_half, fh, run.lane);
            let s1 = Stage(w, run.n, t1, f1, run.lane);
            y = rigid_stages_at(b, run.whole, y, p, run.h, run.hh, run.h6, s0, sh, s1);
            p = place(b, y);
            t0 = t1;
            f0 = f1;
            s++;
            let near = run.ground && near_ground(p, run.ph.ground_height);
            if (subgroupAny(near) || s >= run.steps) {
                break;
            }
        }
        if (run.ground) {
            y = touch_ground(b, y, run.ph);
            p = place(b, y);
        }
    }
    return y;
}

// Whether a vertex of placement `p` may be below `yg`: a margin far above the rounding
// of the vertex heights, so that `touch_ground` is called wherever it would act. Keep
// it a superset of the test in `touch_ground` (shared/ground.wesl).
@if(subgroup_sums)
fn near_ground(p: Placed, yg: f32) -> bool {
    let lim = yg + (abs(yg) + abs(p.v.p0.y) + 1.0) * 1e-4;
    return p.v.p0.y < lim || p.v.p1.y < lim || p.v.p2.y < lim;
}

@compute @workgroup_size(WORKGROUP)
fn rigid_window(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    // Every uniform is read first, outside any control flow (docs/performance.md).
    let ph = physics;
    let run = Run(
        plan.h,
        plan.hh,
        plan.h6,
        plan.first_step,
        plan.steps,
        select(BOMBS, plan.count, DYNAMIC_COUNT),
        window_lane(),
        Whole(ph.gravity.xyz, ph.drag, ph.angular_drag, ph.spin_cap, ph.turn_cos, ph.turn_sin),
        ph.ground_on != 0u && ph.window_ground != 0u,
        ph,
    );
    let w = load_window();
    let lanes = chunk.blocks * LANES;
    // Threads past the chunk's end step a copy of its last lane and store nothing.
    let i = thread_index(wid, nwg, lid);
    let k = min(i, max(lanes, 1u) - 1u);
    let f = load_lane(k);
    let y = rigid_steps(run, w, body_of(f, load_body(k)), load_rigid(k, f));
    if (i < lanes) {
        store_rigid(i, y);
    }
}
