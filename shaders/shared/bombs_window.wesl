// Bomb source of `rk4_window`: the bombs of a planned window (twin of `StageBombs`,
// crates/sim/src/window_plan.rs), tested for activity per bomb by fade. A bomb that is
// not active at `t` (or whose reach is still 0) gets fade 0 or weight 0 and adds ±0,
// which leaves every sum's bits as if it had been skipped (a sum that starts at +0 is
// never −0), so the sums are the CPU's.

import package::shared::bomb::{VertexSums, add_bomb};
import package::shared::plan::{WindowBomb, bomb_fade};
import package::shared::window::{BOMBS, DYNAMIC_COUNT, Window, plan};
@if(subgroup_sums) import package::software::subgroup_sums::dynamic_sums;
@publish @if(subgroup_sums) import package::software::subgroup_sums::window_lane;

// Fades and reaches (`bomb_fade`) of an unrolled window's bombs at one stage time,
// computed once per time and shared by the stages at that time. Keep the length in
// sync with `UNROLLED_MAX` in crates/gpu/src/plan.rs.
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

// The bombs at one stage: the window `w` (unrolled) or the plan's first `n` bombs
// (dynamic), at time `t`; `fades` are the unrolled bombs' at `t`, `lane` is what the
// dynamic sums take (`window_lane`).
struct Stage {
    w: Window,
    n: u32,
    t: f32,
    fades: StageFade,
    lane: u32,
}

// `s` plus the terms of an unrolled window's bomb with fade and reach `fl`.
fn add_slot(s: VertexSums, q0: vec3<f32>, q1: vec3<f32>, q2: vec3<f32>, bomb: WindowBomb, fl: vec2<f32>) -> VertexSums {
    let d = bomb.duration_abc;
    return add_bomb(s, q0, q1, q2, bomb.origin_start.xyz, d.y, d.z, d.w, fl.x, fl.y);
}

// The window's per-vertex sums at `q0`, `q1`, `q2`, in window order.
fn bomb_sums(stage: Stage, q0: vec3<f32>, q1: vec3<f32>, q2: vec3<f32>) -> VertexSums {
    if (DYNAMIC_COUNT) {
        return dynamic_sums(stage.n, stage.t, q0, q1, q2, stage.lane);
    }
    let w = stage.w;
    let st = stage.fades;
    var s = VertexSums(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0));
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
    return s;
}

// This invocation's lane for the dynamic sums (the subgroup variant's lane in its
// group of 8). Read before any branch: subgroup operations need every invocation.
@if(!subgroup_sums)
fn window_lane() -> u32 {
    return 0u;
}

// The plan's first `n` bombs in plan order, each bomb's fade from `bomb_fade`.
@if(!subgroup_sums)
fn dynamic_sums(n: u32, t: f32, q0: vec3<f32>, q1: vec3<f32>, q2: vec3<f32>, lane: u32) -> VertexSums {
    var s = VertexSums(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0));
    for (var k = 0u; k < n; k++) {
        let bomb = plan.bombs[k];
        s = add_slot(s, q0, q1, q2, bomb, bomb_fade(bomb, t));
    }
    return s;
}
