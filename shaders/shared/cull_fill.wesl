// The reach grid's fill (issue 12): the bindings and the per-bomb visit shared by
// `cull_clear`, `cull_count`, `cull_scan` and `cull_scatter` (shaders/sim/), which fill
// the grid that `window_plan` laid out (shaders/shared/cull.wesl) in that order; then
// `cull_sort` (cull_sort.wesl) sorts each cell's short list, so the lists do not
// depend on the order the atomics ran in. Each cell lists, ascending (so in bomb
// order), the bomb indices of the global bombs and of the gridded bombs whose box
// meets it. Twin of `ReachGrid::build` (crates/sim/src/reach_grid.rs).
//
// No pass has a barrier inside a loop: lavapipe and llvmpipe GL dropped whole SIMD
// groups' writes when one workgroup looped over bombs between barriers and one bomb
// of a round met thousands of cells (docs/performance-culling.md).

import package::shared::cull::{CullLists, cell_index, cell_of, gridded_at, sphere_ext, spheres_at};

// Threads per workgroup of the strided passes (clear, count, scatter).
const STRIDE_THREADS: u32 = 64u;

@group(0) @binding(0) var<storage, read> lists: CullLists;
// Per cell `c`: its list is `entries[starts[c]..starts[c + 1]]`.
@group(0) @binding(2) var<storage, read_write> starts: array<u32>;
// Per cell: the count, then the next free entry.
@group(0) @binding(3) var<storage, read_write> fill: array<atomic<u32>>;
@group(0) @binding(4) var<storage, read_write> entries: array<u32>;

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

// Counts (`scatter` false) or enters (true) gridded bomb `j` in the cells it reaches.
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

// The first thread of this invocation in a grid-stride loop, and the stride.
fn stride_of(gid: vec3<u32>, nwg: vec3<u32>) -> vec2<u32> {
    return vec2<u32>(gid.x, nwg.x * STRIDE_THREADS);
}
