// The plan of an `rk4_steps` dispatch (crates/gpu/src/plan.rs). WGSL has no #include:
// the host prepends this file to rk4_step.wgsl, which reads plans, and window_plan.wgsl,
// which writes them on the GPU.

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
