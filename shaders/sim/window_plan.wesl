// The plan of one step made on the GPU: twin of `StepPlan::new` (crates/gpu/src/
// plan.rs) for a single step and of `active_bombs` (crates/sim/src/window_plan.rs),
// over every bomb including those the ball spawned, which only the GPU knows.
//
// One thread scans the bombs in order and lists those that push at some stage time of
// the step (active, reach not 0). Then it writes the indirect dispatch arguments of
// every chunk: `rk4_window` over this plan when the list fits a window, else
// `rk4_step` (which reads the bomb buffer itself); the other kernel gets zero
// workgroups. So a ball scene's step costs its active bombs, not all the bombs spawned
// so far, without a round trip to the CPU.

import package::shared::bomb::{Bomb, is_inf};
import package::shared::plan::{PLAN_MAX_BOMBS, StepPlan, WindowBomb};
import package::shared::step::{Control, StepParams};

@group(0) @binding(0) var<storage, read> bombs: array<Bomb>;
@group(0) @binding(1) var<storage, read> control: Control;
@group(0) @binding(2) var<uniform> step: StepParams;
@group(0) @binding(3) var<storage, read_write> plan: StepPlan;
// Per chunk c: words 6c..6c+3 dispatch `rk4_window`, 6c+3..6c+6 `rk4_step`.
@group(0) @binding(4) var<storage, read_write> args: array<u32>;
// Per chunk: the 2D workgroup counts of `rk4_window` (xy) and of `rk4_step` (zw).
@group(0) @binding(5) var<storage, read> dims: array<vec4<u32>>;

// Whether `bomb` pushes at time `t` (`pushes_during` in plan.rs).
fn pushes(bomb: Bomb, t: f32) -> bool {
    let delta = t - bomb.start;
    if (!(delta >= 0.0 && delta < bomb.duration)) {
        return false;
    }
    return is_inf(bomb.expansion) || delta * bomb.expansion != 0.0;
}

@compute @workgroup_size(1)
fn window_plan() {
    let n = min(control.bomb_count, arrayLength(&bombs));
    var count = 0u;
    for (var k = 0u; k < n; k++) {
        let b = bombs[k];
        if (!(pushes(b, step.t0) || pushes(b, step.t_half) || pushes(b, step.t1))) {
            continue;
        }
        if (count < PLAN_MAX_BOMBS) {
            plan.bombs[count] = WindowBomb(
                vec4<f32>(b.ox, b.oy, b.oz, b.start),
                vec4<f32>(b.duration, b.a, b.b, b.c),
                vec4<f32>(b.expansion, 0.0, 0.0, 0.0),
            );
        }
        count += 1u;
    }
    let fits = count <= PLAN_MAX_BOMBS;
    plan.first_step = step.step_index;
    plan.steps = 1u;
    plan.h = step.h;
    plan.hh = step.hh;
    plan.h6 = step.h6;
    plan.count = min(count, PLAN_MAX_BOMBS);
    for (var c = 0u; c < arrayLength(&dims); c++) {
        let d = dims[c];
        let fused = select(0u, 1u, fits);
        args[6u * c] = d.x * fused;
        args[6u * c + 1u] = d.y;
        args[6u * c + 2u] = 1u;
        args[6u * c + 3u] = d.z * (1u - fused);
        args[6u * c + 4u] = d.w;
        args[6u * c + 5u] = 1u;
    }
}
