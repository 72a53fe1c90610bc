// Bomb source of `rk4_step_culled` (issue 12): per stage, the bombs of one cell of the
// reach grid (shaders/shared/cull.wesl; each cell lists the global bombs too, all in
// bomb order), each tested for activity as in `bombs_buffer.wesl`. Twin of
// `StageBombs::near` (crates/sim/src/window_plan.rs).
//
// A bomb left out has computed distance `d > R ≥ δ·p` at every vertex (the box rule in
// cull.wesl), so `bomb_term` would have selected weight 0 and added ±0: a sum that
// starts at +0 is never −0, so the bits are those of summing every pushing bomb. A
// fragment whose box is at most `M` wide reads the cell of the box's low corner;
// otherwise (or with a coordinate of magnitude 2^60 or more, or not finite) it sums
// every pushing bomb. One list per thread, walked alone: subgroup- and
// workgroup-shared lists were slower (docs/performance-culling.md).

import package::shared::bomb::VertexSums;
import package::shared::bombs_buffer::{add_if_active, bombs};
import package::shared::cull::{CULL_GRID, CullLists, bounded3, cell_index, cell_of};

@group(0) @binding(6) var<storage, read> lists: CullLists;
// Per cell `c`: its bomb indices are `entries[starts[c]..starts[c + 1]]`.
@group(0) @binding(7) var<storage, read> starts: array<u32>;
@group(0) @binding(8) var<storage, read> entries: array<u32>;

// The grid as the kernel read it (before any branch).
struct Grid {
    corner: vec3<f32>,
    inv_cell: f32,
    dims: vec3<u32>,
    on: bool,
    pushing: u32,
    margin: f32,
}

struct Stage {
    t: f32,
    grid: Grid,
}

// The grid header, read once per thread outside control flow.
fn read_grid() -> Grid {
    return Grid(
        lists.corner,
        lists.inv_cell,
        lists.dims,
        lists.mode == CULL_GRID,
        lists.pushing,
        lists.margin,
    );
}

// Positions `first..end` of the pushing list (`cell` false) or of a cell's entries.
struct List {
    first: u32,
    end: u32,
    cell: bool,
}

// The bomb index at position `k` of `l`.
fn bomb_at(l: List, k: u32) -> u32 {
    if (l.cell) {
        return entries[k];
    }
    return lists.items[k];
}

// The cell holding `lo` when `lo..hi` is at most `M` wide and bounded, else every
// pushing bomb.
fn list_of(g: Grid, lo: vec3<f32>, hi: vec3<f32>) -> List {
    let w = hi - lo;
    let local = g.on && bounded3(lo) && bounded3(hi) && w.x <= g.margin && w.y <= g.margin && w.z <= g.margin;
    if (!local) {
        return List(0u, g.pushing, false);
    }
    let c = cell_index(cell_of(lo, g.corner, g.inv_cell, g.dims), g.dims);
    return List(starts[c], starts[c + 1u], true);
}

// The bombs of `l` summed at `q0`, `q1`, `q2` by this lane alone, in bomb order.
fn lane_sums(stage: Stage, q0: vec3<f32>, q1: vec3<f32>, q2: vec3<f32>, l: List) -> VertexSums {
    var s = VertexSums(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0));
    for (var k = l.first; k < l.end; k++) {
        s = add_if_active(s, stage.t, bombs[bomb_at(l, k)], q0, q1, q2);
    }
    return s;
}

// The pushing bombs' per-vertex sums at `q0`, `q1`, `q2`, in bomb order: the cell of
// this fragment's box.
fn bomb_sums(stage: Stage, q0: vec3<f32>, q1: vec3<f32>, q2: vec3<f32>) -> VertexSums {
    let l = list_of(stage.grid, min(q0, min(q1, q2)), max(q0, max(q1, q2)));
    return lane_sums(stage, q0, q1, q2, l);
}
