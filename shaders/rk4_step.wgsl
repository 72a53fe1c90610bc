// One classical RK4 step per fragment (SPEC §3). GPU twin of `crates/sim/src/rk4_step.rs`
// (`rk4_fragment`); `bomb.wgsl` and `accel.wgsl` are prepended.
//
// Buffers are the CPU's AoSoA blocks unchanged: keep in sync with
// `exploder_sim::fragments::{RestBlock, StateBlock}`. Fragment i of a chunk is block
// i / 8, lane i % 8; RestBlock = 9 rows (r0.xyz, r1.xyz, r2.xyz) × 8 lanes (72 f32),
// StateBlock = x rows then u rows, 3 × 8 each (48 f32).

// Keep in sync with `StepParams` in crates/gpu/src/layout.rs.
struct StepParams {
    t0: f32,
    t_half: f32,
    t1: f32,
    h: f32,
    hh: f32,
    h6: f32,
    ball_on: u32,
    _pad: u32,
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

@group(0) @binding(0) var<storage, read> rest: array<f32>;
@group(0) @binding(1) var<storage, read_write> state: array<f32>;
@group(0) @binding(2) var<storage, read> bombs: array<Bomb>;
@group(0) @binding(3) var<storage, read> control: Control;
@group(0) @binding(4) var<uniform> step: StepParams;
@group(0) @binding(5) var<uniform> chunk: ChunkInfo;

fn bomb_count() -> u32 {
    return min(control.bomb_count, arrayLength(&bombs));
}

fn rest_vertex(b: u32, l: u32, j: u32) -> vec3<f32> {
    let base = b * 72u + 3u * j * 8u + l;
    return vec3<f32>(rest[base], rest[base + 8u], rest[base + 16u]);
}

// 64 threads per workgroup; large dispatches are 2D (x × y workgroups) to respect
// max_compute_workgroups_per_dimension.
@compute @workgroup_size(64)
fn rk4_step(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let i = (wid.y * nwg.x + wid.x) * 64u + lid;
    if (i >= chunk.blocks * 8u) {
        return;
    }
    let b = i / 8u;
    let l = i % 8u;
    let r0 = rest_vertex(b, l, 0u);
    let r1 = rest_vertex(b, l, 1u);
    let r2 = rest_vertex(b, l, 2u);
    let sb = b * 48u + l;
    let x = vec3<f32>(state[sb], state[sb + 8u], state[sb + 16u]);
    let u = vec3<f32>(state[sb + 24u], state[sb + 32u], state[sb + 40u]);

    let h = step.h;
    let hh = step.hh;
    let k1x = u;
    let k1u = fragment_acceleration(step.t0, r0, r1, r2, x);
    let k2x = u + k1u * hh;
    let k2u = fragment_acceleration(step.t_half, r0, r1, r2, x + k1x * hh);
    let k3x = u + k2u * hh;
    let k3u = fragment_acceleration(step.t_half, r0, r1, r2, x + k2x * hh);
    let k4x = u + k3u * h;
    let k4u = fragment_acceleration(step.t1, r0, r1, r2, x + k3x * h);
    let x1 = x + (k1x + k2x * 2.0 + k3x * 2.0 + k4x) * step.h6;
    let u1 = u + (k1u + k2u * 2.0 + k3u * 2.0 + k4u) * step.h6;

    state[sb] = x1.x;
    state[sb + 8u] = x1.y;
    state[sb + 16u] = x1.z;
    state[sb + 24u] = u1.x;
    state[sb + 32u] = u1.y;
    state[sb + 40u] = u1.z;
}
