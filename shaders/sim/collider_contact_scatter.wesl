// Step 3 of a collider's contact pass (see shared/collider_contact.wesl): each hit moved
// along `v` by `(1 − σ)·h` onto the collider, marked hit, and its bomb written at the
// block's offset from `spawn_scan`, in lane order. Twin of the moves and spawns of
// `crates/sim/src/collider_contact.rs`.

import package::shared::bomb::Bomb;
import package::shared::collider_contact::{centred_fragment, collider, collider_bombs, collider_chunk, collider_groups, collider_hit, collider_spawn_strength, contacts};
import package::shared::fragments::{LANES, STATE_FLOATS, state};
import package::shared::step::{WORKGROUP, workgroup_index};

var<workgroup> wg_scan: array<u32, WORKGROUP>;

@compute @workgroup_size(WORKGROUP)
fn collider_contact_scatter(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let w = workgroup_index(wid, nwg);
    let b = w * WORKGROUP + lid;
    let live = b < collider_chunk.blocks;
    var mask = 0u;
    if (live) {
        mask = contacts.blocks[b].mask;
    }
    let mine = countOneBits(mask >> 8u);
    wg_scan[lid] = mine;
    workgroupBarrier();
    for (var off = 1u; off < WORKGROUP; off <<= 1u) {
        var add = 0u;
        if (lid >= off) {
            add = wg_scan[lid - off];
        }
        workgroupBarrier();
        wg_scan[lid] += add;
        workgroupBarrier();
    }
    if (!live || mask == 0u || w >= collider_chunk.groups) {
        return;
    }
    var slot = collider_groups[w] + wg_scan[lid] - mine;
    let cap = arrayLength(&collider_bombs);
    let v = collider.velocity.xyz;
    for (var l = 0u; l < LANES; l++) {
        if ((mask & (1u << l)) == 0u) {
            continue;
        }
        let f = centred_fragment(b, l);
        let m = (1.0 - contacts.blocks[b].sigma[l]) * collider.h;
        let sb = b * STATE_FLOATS + l;
        state[sb] += v.x * m;
        state[sb + LANES] += v.y * m;
        state[sb + 2u * LANES] += v.z * m;
        if ((mask & (1u << (l + 8u))) != 0u) {
            let s = collider_spawn_strength(b, l, f.n);
            // Past the capacity the count still grows: the host reports
            // GpuError::SpawnCapacity instead of losing bombs silently.
            if (slot < cap) {
                var bomb: Bomb;
                bomb.ox = f.c.x;
                bomb.oy = f.c.y;
                bomb.oz = f.c.z;
                bomb.start = collider.t1;
                bomb.duration = collider.duration;
                bomb.a = collider.a0 / s;
                bomb.b = collider.b0 / s;
                bomb.c = collider.c0 / s;
                bomb.expansion = collider.p0 * s;
                collider_bombs[slot] = bomb;
            }
            slot += 1u;
        }
    }
    collider_hit[b] |= mask & 0xffu;
}
