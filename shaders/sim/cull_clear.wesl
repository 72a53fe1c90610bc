// Pass 1 of the reach grid's fill (shaders/shared/cull_fill.wesl): every cell's count
// starts at the global bombs'.

import package::shared::cull::CULL_GRID;
import package::shared::cull_fill::{STRIDE_THREADS, fill, lists, stride_of};

@compute @workgroup_size(STRIDE_THREADS)
fn cull_clear(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    if (lists.mode != CULL_GRID) {
        return;
    }
    let s = stride_of(gid, nwg);
    let global = lists.global;
    for (var c = s.x; c < lists.cells; c += s.y) {
        atomicStore(&fill[c], global);
    }
}
