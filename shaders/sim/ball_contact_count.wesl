// Step 1 of a contact pass (see shared/ball_contact.wesl): each block's contacts as a
// mask, and each workgroup's count of spawned bombs. Twin of the contact tests of
// `crates/sim/src/ball_contact.rs`.

import package::shared::ball_contact::{chunk, fragment_contact, groups, hit, masks, spawn_strength, step};
import package::shared::fragments::LANES;
import package::shared::step::{WORKGROUP, workgroup_index};

var<workgroup> wg_spawns: atomic<u32>;

@compute @workgroup_size(WORKGROUP)
fn ball_contact_count(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let w = workgroup_index(wid, nwg);
    let b = w * WORKGROUP + lid;
    var mask = 0u;
    if (b < chunk.blocks && step.ball_on != 0u) {
        let hb = hit[b];
        if (hb != 0xffu) {
            for (var l = 0u; l < LANES; l++) {
                if ((hb & (1u << l)) != 0u) {
                    continue;
                }
                let c = fragment_contact(b, l);
                if (c.found) {
                    mask |= 1u << l;
                    if (spawn_strength(b, l, c.n) != 0.0) {
                        mask |= 1u << (l + 8u);
                    }
                }
            }
        }
        masks[b] = mask;
    }
    atomicAdd(&wg_spawns, countOneBits(mask >> 8u));
    workgroupBarrier();
    if (lid == 0u && w < chunk.groups) {
        groups[w] = atomicLoad(&wg_spawns);
    }
}
