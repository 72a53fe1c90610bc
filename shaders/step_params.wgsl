// The per-step and per-chunk structs that every simulation kernel binds. WGSL has no
// #include: the host prepends this file to rk4_step.wgsl, ball_contact.wgsl,
// spawn_scan.wgsl and window_plan.wgsl (crates/gpu/src/kernels.rs).

// Keep in sync with `StepParams` in crates/gpu/src/layout.rs.
struct StepParams {
    t0: f32,
    t_half: f32,
    t1: f32,
    h: f32,
    hh: f32,
    h6: f32,
    ball_on: u32,
    step_index: u32,
    centre: vec4<f32>,
}

// Keep in sync with `Control` in crates/gpu/src/layout.rs.
struct Control {
    bomb_count: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

// Keep in sync with `ChunkInfo` in crates/gpu/src/layout.rs.
struct ChunkInfo {
    blocks: u32,
    groups: u32,
    _pad0: u32,
    _pad1: u32,
}
