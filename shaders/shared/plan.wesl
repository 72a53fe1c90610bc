// The plan of an `rk4_window` dispatch (crates/gpu/src/plan.rs): its steps and its
// window of bombs, written by the host or by the `window_plan` kernel.

import package::shared::bomb::bomb_envelope;

// Keep in sync with `WindowBomb` in crates/gpu/src/plan.rs: a `Bomb` in vec4s, since
// uniform arrays need a 16-byte stride.
struct WindowBomb {
    origin_start: vec4<f32>,
    duration_abc: vec4<f32>,
    expansion: vec4<f32>,
}

// Bombs one plan holds. Keep in sync with `PLAN_MAX_BOMBS` in crates/gpu/src/plan.rs.
const PLAN_MAX_BOMBS: u32 = 1024u;

// Keep in sync with `PlanHeader` and `StepPlan::write_to` in crates/gpu/src/plan.rs.
struct StepPlan {
    first_step: u32,
    steps: u32,
    h: f32,
    hh: f32,
    h6: f32,
    count: u32,
    _pad0: u32,
    _pad1: u32,
    bombs: array<WindowBomb, PLAN_MAX_BOMBS>,
}

// Fade `1 − δ/ε` (0 while the bomb is not active at `t`) and reach limit of a window's
// bomb at time `t` (`bomb_envelope`). A bomb active with reach 0 keeps its fade: its
// weight is 0 at every distance.
fn bomb_fade(bomb: WindowBomb, t: f32) -> vec2<f32> {
    let env = bomb_envelope(bomb.origin_start.w, bomb.duration_abc.x, bomb.expansion.x, t);
    return vec2<f32>(select(0.0, env.fade, env.on), env.limit);
}
