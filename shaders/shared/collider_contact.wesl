// The collider contact pass (docs/model.md §8): what its kernels share. GPU twin of
// `crates/sim/src/collider_contact.rs`; the walk is shared/collider.wesl.
//
// Like the ball's pass (shared/ball_contact.wesl), one collider's pass over one chunk is
// three dispatches, so spawned bombs come out in fragment order:
//   1. `collider_contact_count`: one thread per block walks the BVH for its lanes not yet
//      hit and stores a `BlockContacts` (mask: bits 0–7 hit, 8–15 "spawns a bomb"; σ
//      per lane), so the scatter does not walk again; each workgroup writes its spawn
//      count and adds its BVH nodes visited to the record's 64-bit counter.
//   2. `spawn_scan`: the workgroups' bomb offsets from the current bomb count.
//   3. `collider_contact_scatter`: moves each hit along `v` by `(1 − σ)·h`, marks it hit
//      and writes its bomb at the centroid before the move.
// The two kernels bind different buffers (the walk's BVH, the bombs), each its own
// layout, to stay within 8 storage buffers. WESL feature `rotation`: `l` from the
// current normal and binding 9 the spin blocks, as the ball's pass.

import package::shared::ball_contact::{current_normal, rest_normal, stored_quat};
import package::shared::bomb::Bomb;
import package::shared::fragments::{LANES, rest_vertex, state_rows};
import package::shared::pose::{placed_fragment, shape_of};
import package::shared::collider::Shear;
import package::shared::step::ChunkInfo;
@if(rotation) import package::shared::ball_contact::contact_strength;

// Keep in sync with `ColliderParams` in crates/gpu/src/collider.rs: one slot per step
// and collider, bound at a dynamic offset.
struct ColliderParams {
    // `X(t)` (xyz).
    origin: vec4<f32>,
    inv: vec4<f32>,
    shear: vec4<f32>,
    axes: vec4<u32>,
    velocity: vec4<f32>,
    vhat: vec4<f32>,
    h: f32,
    t1: f32,
    speed: f32,
    k: f32,
    duration: f32,
    a0: f32,
    b0: f32,
    c0: f32,
    p0: f32,
    pad0: f32,
    pad1: f32,
    pad2: f32,
}

// One block's decisions: bits 0–7 hit, 8–15 spawns a bomb; σ per hit lane.
struct BlockContacts {
    sigma: array<f32, 8>,
    mask: u32,
}

// The per-chunk record of one collider: BVH nodes visited over the whole run (low and
// high words), then one `BlockContacts` per block.
struct ColliderContacts {
    visits_lo: atomic<u32>,
    visits_hi: atomic<u32>,
    blocks: array<BlockContacts>,
}

@group(0) @binding(2) var<storage, read_write> collider_hit: array<u32>;
@group(0) @binding(3) var<storage, read_write> collider_bombs: array<Bomb>;
@group(0) @binding(4) var<storage, read_write> contacts: ColliderContacts;
@group(0) @binding(5) var<storage, read_write> collider_groups: array<u32>;
@group(0) @binding(6) var<uniform> collider: ColliderParams;
@group(0) @binding(7) var<uniform> collider_chunk: ChunkInfo;
// `l` per fragment from the rest normal, made on the host (GPU `pow` is not correctly
// rounded; see shared/ball_contact.wesl).
@if(!rotation) @group(0) @binding(9) var<storage, read> collider_strength: array<f32>;

fn collider_shear() -> Shear {
    return Shear(collider.axes.xyz, collider.shear.xyz, collider.inv.xyz);
}

// The current centroid `c = m + x` and unit normal of fragment (b, l).
struct Centred {
    c: vec3<f32>,
    n: vec3<f32>,
}

fn centred_fragment(b: u32, l: u32) -> Centred {
    let s = shape_of(rest_vertex(b, l, 0u), rest_vertex(b, l, 1u), rest_vertex(b, l, 2u));
    let pl = placed_fragment(s, state_rows(b, l, 0u), stored_quat(b, l));
    return Centred(pl.pose.c, current_normal(pl, rest_normal(s)));
}

@if(!rotation)
fn collider_spawn_strength(b: u32, l: u32, n: vec3<f32>) -> f32 {
    return collider_strength[b * LANES + l];
}

@if(rotation)
fn collider_spawn_strength(b: u32, l: u32, n: vec3<f32>) -> f32 {
    return contact_strength(collider.vhat.xyz, collider.speed, collider.k, n);
}
