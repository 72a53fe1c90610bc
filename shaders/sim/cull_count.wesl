// Pass 2 of the reach grid's fill (shaders/shared/cull_fill.wesl): each gridded bomb
// counts itself in the cells it reaches.

import package::shared::cull::CULL_GRID;
import package::shared::cull_fill::{STRIDE_THREADS, lists, stride_of, visit_one};

@compute @workgroup_size(STRIDE_THREADS)
fn cull_count(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    if (lists.mode != CULL_GRID) {
        return;
    }
    let s = stride_of(gid, nwg);
    for (var j = s.x; j < lists.gridded; j += s.y) {
        visit_one(j, false);
    }
}
