// Test kernel: the BVH walk of shared/collider.wesl for a list of segment origins
// `o_i` under one shear, for the walk's oracles (crates/gpu/tests/collider.rs).
//
// `origins` holds one vec4 per segment (xyz); `walks` gets per segment
// (found, σ bits, triangle, nodes visited).

import package::shared::collider::{Shear, collider_walk};

// Keep in sync with `ColliderProbeParams` in crates/gpu/src/collider/probe.rs.
struct ColliderProbeParams {
    inv: vec4<f32>,
    shear: vec4<f32>,
    axes: vec4<u32>,
    count: u32,
    pad0: u32,
    pad1: u32,
    pad2: u32,
}

@group(0) @binding(0) var<storage, read> origins: array<vec4<f32>>;
@group(0) @binding(1) var<storage, read_write> walks: array<vec4<u32>>;
@group(0) @binding(2) var<uniform> probe: ColliderProbeParams;

@compute @workgroup_size(64)
fn collider_probe(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= probe.count) {
        return;
    }
    let sh = Shear(probe.axes.xyz, probe.shear.xyz, probe.inv.xyz);
    let w = collider_walk(origins[i].xyz, sh);
    walks[i] = vec4<u32>(select(0u, 1u, w.found), bitcast<u32>(w.sigma), w.triangle, w.visited);
}
