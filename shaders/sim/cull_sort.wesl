// Sorts each cell of the reach grid that `cull_scatter` filled into bomb order
// (shaders/shared/cull.wesl): the scatter's atomics ran in any order. A dispatch of
// its own after `cull_scatter`, spread over several workgroups.

import package::shared::cull::{CULL_GRID, CullLists};

const THREADS: u32 = 256u;

// The bindings of the fill passes (shaders/shared/cull_fill.wesl: one layout for all;
// `fill`, binding 3, unused here).
@group(0) @binding(0) var<storage, read> lists: CullLists;
@group(0) @binding(2) var<storage, read_write> starts: array<u32>;
@group(0) @binding(4) var<storage, read_write> entries: array<u32>;

// Sorts one cell's list ascending (insertion sort: lists are short).
fn sort_cell(c: u32) {
    let begin = starts[c];
    let end = starts[c + 1u];
    for (var i = begin + 1u; i < end; i++) {
        let v = entries[i];
        var k = i;
        while (k > begin && entries[k - 1u] > v) {
            entries[k] = entries[k - 1u];
            k -= 1u;
        }
        entries[k] = v;
    }
}

@compute @workgroup_size(THREADS)
fn cull_sort(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    if (lists.mode != CULL_GRID) {
        return;
    }
    let stride = nwg.x * THREADS;
    for (var c = gid.x; c < lists.cells; c += stride) {
        sort_cell(c);
    }
}
