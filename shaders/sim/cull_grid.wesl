// Fills the reach grid that `window_plan` laid out (shaders/shared/cull.wesl): each
// cell lists, ascending (so in bomb order), the bomb indices of the global bombs and
// of the gridded bombs whose box meets it. Twin of `ReachGrid::build`
// (crates/sim/src/reach_grid.rs).
//
// One workgroup: count per cell with atomics, an exclusive scan, a scatter with
// atomics; then `cull_sort` (cull_sort.wesl) sorts each cell's short list, so the lists do not depend
// on the order the atomics ran in.

import package::shared::cull::{CULL_GRID, CullLists, cell_index, cell_of, global_at, gridded_at, sphere_ext, spheres_at};

const THREADS: u32 = 256u;

@group(0) @binding(0) var<storage, read> lists: CullLists;
// Per cell `c`: its list is `entries[starts[c]..starts[c + 1]]`.
@group(0) @binding(2) var<storage, read_write> starts: array<u32>;
// Per cell: the count, then the next free entry.
@group(0) @binding(3) var<storage, read_write> fill: array<atomic<u32>>;
@group(0) @binding(4) var<storage, read_write> entries: array<u32>;

var<workgroup> partial: array<u32, THREADS>;

// Centre and reach of the `j`-th gridded bomb, and its index in the bomb buffer.
struct Gridded {
    o: vec3<f32>,
    r: f32,
    k: u32,
}

fn gridded(j: u32) -> Gridded {
    let capacity = lists.capacity;
    let p = lists.items[gridded_at(capacity) + j];
    let at = spheres_at(capacity) + 4u * p;
    let o = vec3<f32>(
        bitcast<f32>(lists.items[at]),
        bitcast<f32>(lists.items[at + 1u]),
        bitcast<f32>(lists.items[at + 2u]),
    );
    return Gridded(o, bitcast<f32>(lists.items[at + 3u]), lists.items[p]);
}

// Whether the sphere of `g` can reach a vertex of a fragment whose box (at most `M`
// wide) has its low corner in cell `c`: the cell grown by `M` upwards, and on every
// side by slack for the rounding of the cell index (relative 2^-10 of a cell, 2^-18
// of the coordinates), lies within `R·(1 + 2^-10)` of the centre (`d` rounds by a
// few ulp). Cells of the box `o ± ext` that fail are left out.
fn reaches(g: Gridded, c: vec3<u32>) -> bool {
    let cell = 1.0 / lists.inv_cell;
    let corner = lists.corner;
    let k = vec3<f32>(c);
    let slack = cell * 0.0009765625 + (abs(corner) + abs(g.o) + (k + 1.0) * cell) * 3.814697265625e-6;
    let lo = corner + k * cell - slack;
    let hi = corner + (k + 1.0) * cell + lists.margin + slack;
    let gap = max(max(lo - g.o, g.o - hi), vec3<f32>(0.0));
    let r = g.r * 1.0009765625 + 1e-30;
    return gap.x * gap.x + gap.y * gap.y + gap.z * gap.z <= r * r;
}

// Counts (`scatter` false) or enters (true) the gridded bombs in their cells, one
// bomb per thread per round, rounds separated by barriers (llvmpipe GL miscounted when
// one thread looped over several bombs between barriers).
fn visit(lid: u32, scatter: bool) {
    let gridded = lists.gridded;
    for (var base = 0u; base < gridded; base += THREADS) {
        let j = base + lid;
        if (j < gridded) {
            visit_one(j, scatter);
        }
        storageBarrier();
    }
}

fn visit_one(j: u32, scatter: bool) {
    let corner = lists.corner;
    let inv_cell = lists.inv_cell;
    let dims = lists.dims;
    let g = gridded(j);
    let ext = sphere_ext(g.o, g.r, lists.margin);
    let a = cell_of(g.o - ext, corner, inv_cell, dims);
    let b = cell_of(g.o + ext, corner, inv_cell, dims);
    for (var z = a.z; z <= b.z; z++) {
        for (var y = a.y; y <= b.y; y++) {
            for (var x = a.x; x <= b.x; x++) {
                let v = vec3<u32>(x, y, z);
                if (!reaches(g, v)) {
                    continue;
                }
                let c = cell_index(v, dims);
                if (scatter) {
                    entries[atomicAdd(&fill[c], 1u)] = g.k;
                } else {
                    atomicAdd(&fill[c], 1u);
                }
            }
        }
    }
}

@compute @workgroup_size(THREADS)
fn cull_grid(@builtin(local_invocation_index) lid: u32) {
    // Read-only storage: uniform across the workgroup, so the barriers below are too.
    if (lists.mode != CULL_GRID) {
        return;
    }
    let cells = lists.cells;
    let per = (cells + THREADS - 1u) / THREADS;
    let first = min(lid * per, cells);
    let last = min(first + per, cells);
    let global = lists.global;
    for (var c = first; c < last; c++) {
        atomicStore(&fill[c], global);
    }
    storageBarrier();
    visit(lid, false);
    storageBarrier();
    // Exclusive scan: each thread sums its run of cells, thread 0 scans the runs.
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
    storageBarrier();
    visit(lid, true);
}
