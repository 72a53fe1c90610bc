// Pass 3 of the reach grid's fill (shaders/shared/cull_fill.wesl): each cell's start.

import package::shared::cull::{CULL_GRID, global_at};
import package::shared::cull_fill::{entries, fill, lists, starts};

// Threads of the one workgroup.
const THREADS: u32 = 256u;

var<workgroup> partial: array<u32, THREADS>;

// Exclusive scan of the counts into `starts` (each thread sums its run of cells,
// thread 0 scans the runs); each cell's fill then points past its global bombs,
// which are copied in here.
@compute @workgroup_size(THREADS)
fn cull_scan(@builtin(local_invocation_index) lid: u32) {
    // Read-only storage: uniform across the workgroup, so the barriers below are too.
    if (lists.mode != CULL_GRID) {
        return;
    }
    let cells = lists.cells;
    let per = (cells + THREADS - 1u) / THREADS;
    let first = min(lid * per, cells);
    let last = min(first + per, cells);
    let global = lists.global;
    var run = 0u;
    for (var c = first; c < last; c++) {
        run += atomicLoad(&fill[c]);
    }
    partial[lid] = run;
    workgroupBarrier();
    if (lid == 0u) {
        var total = 0u;
        for (var t = 0u; t < THREADS; t++) {
            let v = partial[t];
            partial[t] = total;
            total += v;
        }
        starts[cells] = total;
    }
    workgroupBarrier();
    var at = partial[lid];
    let globals = global_at(lists.capacity);
    for (var c = first; c < last; c++) {
        let k = atomicLoad(&fill[c]);
        starts[c] = at;
        for (var i = 0u; i < global; i++) {
            entries[at + i] = lists.items[lists.items[globals + i]];
        }
        atomicStore(&fill[c], at + global);
        at += k;
    }
}
