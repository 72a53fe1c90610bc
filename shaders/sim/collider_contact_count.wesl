// Step 1 of a collider's contact pass (see shared/collider_contact.wesl): each block's
// entries as a `BlockContacts`, each workgroup's count of spawned bombs, and the BVH
// nodes visited. Twin of the tests of `crates/sim/src/collider_contact.rs`.

import package::shared::collider::collider_walk;
import package::shared::collider_contact::{BlockContacts, centred_fragment, collider, collider_chunk, collider_groups, collider_hit, collider_shear, collider_spawn_strength, contacts};
import package::shared::fragments::LANES;
import package::shared::step::{WORKGROUP, workgroup_index};

var<workgroup> wg_spawns: atomic<u32>;
var<workgroup> wg_visits: atomic<u32>;

@compute @workgroup_size(WORKGROUP)
fn collider_contact_count(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let w = workgroup_index(wid, nwg);
    let b = w * WORKGROUP + lid;
    var mask = 0u;
    var visits = 0u;
    if (b < collider_chunk.blocks) {
        var rec: BlockContacts;
        let hb = collider_hit[b];
        if (hb != 0xffu) {
            let sh = collider_shear();
            for (var l = 0u; l < LANES; l++) {
                if ((hb & (1u << l)) != 0u) {
                    continue;
                }
                let f = centred_fragment(b, l);
                let walk = collider_walk(f.c - collider.origin.xyz, sh);
                visits += walk.visited;
                if (walk.found) {
                    mask |= 1u << l;
                    rec.sigma[l] = walk.sigma;
                    if (collider_spawn_strength(b, l, f.n) != 0.0) {
                        mask |= 1u << (l + 8u);
                    }
                }
            }
        }
        rec.mask = mask;
        contacts.blocks[b] = rec;
    }
    atomicAdd(&wg_spawns, countOneBits(mask >> 8u));
    atomicAdd(&wg_visits, visits);
    workgroupBarrier();
    if (lid == 0u && w < collider_chunk.groups) {
        collider_groups[w] = atomicLoad(&wg_spawns);
        // A 64-bit sum from 32-bit atomics: a wrap of the low word carries.
        let v = atomicLoad(&wg_visits);
        let old = atomicAdd(&contacts.visits_lo, v);
        if (old + v < old) {
            atomicAdd(&contacts.visits_hi, 1u);
        }
    }
}
