// Test kernel: evaluates the acceleration of the force seam (shared/forces.wesl, bomb
// buffer source) for a list of fragments at one time, for the docs/model.md §3 oracles and tools.
//
// `tris` holds per fragment 12 f32: r0.xyz, r1.xyz, r2.xyz, x.xyz; `out` gets A as
// vec4 (w unused). The bombs are bound at binding 2 (shared/bombs_buffer.wesl).

import package::shared::bombs_buffer::{Stage, buffer_bombs};
import package::shared::forces::acceleration;

// Keep in sync with `ProbeParams` in crates/gpu/src/probe.rs.
struct ProbeParams {
    t: f32,
    count: u32,
    bomb_count: u32,
    _pad: u32,
}

@group(0) @binding(0) var<storage, read> tris: array<f32>;
@group(0) @binding(1) var<storage, read_write> out: array<vec4<f32>>;
@group(0) @binding(3) var<uniform> params: ProbeParams;

@compute @workgroup_size(64)
fn accel_probe(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= params.count) {
        return;
    }
    let b = i * 12u;
    let r0 = vec3<f32>(tris[b], tris[b + 1u], tris[b + 2u]);
    let r1 = vec3<f32>(tris[b + 3u], tris[b + 4u], tris[b + 5u]);
    let r2 = vec3<f32>(tris[b + 6u], tris[b + 7u], tris[b + 8u]);
    let x = vec3<f32>(tris[b + 9u], tris[b + 10u], tris[b + 11u]);
    let stage = Stage(params.t, buffer_bombs(params.bomb_count));
    out[i] = vec4<f32>(acceleration(stage, r0, r1, r2, x), 0.0);
}
