// The per-step and per-chunk parameters that the simulation kernels bind.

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

// Threads per workgroup of the per-fragment kernels. Keep in sync with `WORKGROUP` in
// crates/gpu/src/layout.rs.
const WORKGROUP: u32 = 64u;

// The workgroup's index in a dispatch: large dispatches are 2D (x × y workgroups) to
// respect max_compute_workgroups_per_dimension.
fn workgroup_index(wid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return wid.y * nwg.x + wid.x;
}

// This thread's index in a 2D dispatch of WORKGROUP threads per workgroup.
fn thread_index(wid: vec3<u32>, nwg: vec3<u32>, lid: u32) -> u32 {
    return workgroup_index(wid, nwg) * WORKGROUP + lid;
}
