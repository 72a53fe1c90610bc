// Step 2 of a contact pass (docs/model.md §4, see shared/ball_contact.wesl): exclusive prefix sum
// of the bombs each workgroup of `ball_contact_count` spawns, offset by the current bomb
// count, which it then advances. One workgroup walks the group counts in tiles of 256,
// so chunks are scanned in order and bombs land in fragment order across chunks too.
// Twin of the spawn order of `crates/sim/src/ball_contact.rs`.

import package::shared::step::{ChunkInfo, Control};

@group(0) @binding(0) var<storage, read_write> groups: array<u32>;
@group(0) @binding(1) var<storage, read_write> control: Control;
@group(0) @binding(2) var<uniform> chunk: ChunkInfo;

var<workgroup> tile: array<u32, 256>;
var<workgroup> carry: u32;

@compute @workgroup_size(256)
fn spawn_scan(@builtin(local_invocation_index) lid: u32) {
    let n = chunk.groups;
    if (lid == 0u) {
        carry = control.bomb_count;
    }
    workgroupBarrier();
    let tiles = (n + 255u) / 256u;
    for (var t = 0u; t < tiles; t++) {
        let i = t * 256u + lid;
        var v = 0u;
        if (i < n) {
            v = groups[i];
        }
        tile[lid] = v;
        workgroupBarrier();
        for (var off = 1u; off < 256u; off <<= 1u) {
            var add = 0u;
            if (lid >= off) {
                add = tile[lid - off];
            }
            workgroupBarrier();
            tile[lid] += add;
            workgroupBarrier();
        }
        let base = carry;
        if (i < n) {
            groups[i] = base + tile[lid] - v;
        }
        workgroupBarrier();
        if (lid == 255u) {
            carry = base + tile[255];
        }
        workgroupBarrier();
    }
    if (lid == 0u) {
        control.bomb_count = carry;
    }
}
