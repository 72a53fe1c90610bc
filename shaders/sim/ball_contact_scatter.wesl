// Step 3 of a contact pass (see shared/ball_contact.wesl): each block's contacts pushed
// out and marked hit, their bombs written at the block's offset from `spawn_scan`, in
// lane order. Twin of the pushes and spawns of `crates/sim/src/ball_contact.rs`.

import package::shared::ball_contact::{ball, bombs, chunk, fragment_contact, groups, hit, masks, spawn_strength, step};
import package::shared::bomb::Bomb;
import package::shared::fragments::{LANES, STATE_FLOATS, state};
import package::shared::step::{WORKGROUP, workgroup_index};

var<workgroup> wg_scan: array<u32, WORKGROUP>;

@compute @workgroup_size(WORKGROUP)
fn ball_contact_scatter(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let w = workgroup_index(wid, nwg);
    let b = w * WORKGROUP + lid;
    let live = b < chunk.blocks && step.ball_on != 0u;
    var mask = 0u;
    if (live) {
        mask = masks[b];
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
    if (!live || mask == 0u || w >= chunk.groups) {
        return;
    }
    var slot = groups[w] + wg_scan[lid] - mine;
    let cap = arrayLength(&bombs);
    for (var l = 0u; l < LANES; l++) {
        if ((mask & (1u << l)) == 0u) {
            continue;
        }
        let c = fragment_contact(b, l);
        let sb = b * STATE_FLOATS + l;
        state[sb] += c.n.x * c.push;
        state[sb + LANES] += c.n.y * c.push;
        state[sb + 2u * LANES] += c.n.z * c.push;
        if ((mask & (1u << (l + 8u))) != 0u) {
            let s = spawn_strength(b, l, c.n);
            // Past the capacity the count still grows: the host sees it and reports
            // GpuError::SpawnCapacity instead of losing bombs silently.
            if (slot < cap) {
                var bomb: Bomb;
                bomb.ox = c.q.x;
                bomb.oy = c.q.y;
                bomb.oz = c.q.z;
                bomb.start = step.t1;
                bomb.duration = ball.duration;
                bomb.a = ball.a0 / s;
                bomb.b = ball.b0 / s;
                bomb.c = ball.c0 / s;
                bomb.expansion = ball.p0 * s;
                bombs[slot] = bomb;
            }
            slot += 1u;
        }
    }
    hit[b] |= mask & 0xffu;
}
