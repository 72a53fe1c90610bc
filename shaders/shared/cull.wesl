// The reach grid of one ball step on the GPU (issue 12): which bombs can push a
// fragment. `window_plan` lists the step's pushing bombs and their reach spheres and
// sizes the grid, the fill passes (`cull_fill.wesl`) fill the cells, `rk4_step_culled`
// (`bombs_culled.wesl`) reads one cell per fragment and stage. GPU twin of
// crates/sim/src/reach_grid.rs.
//
// Box rule: a gridded bomb with reach `R` (the largest of its stage reaches in the
// step) is entered in every cell that its box `o ± ext` meets, `ext` from `sphere_ext`:
// `R` plus the margin `M` plus slack for rounding. A fragment whose box of vertices is
// at most `M` wide (per axis) reads only the cell of the box's low corner `lo`: a
// vertex at computed distance `d ≤ R` from `o` lies within `R` of `o` up to sqrt's few
// ulp, so `lo` lies in the sphere's box, and the cell index is monotone in the
// coordinate (`cell_coord`: one subtraction and one product, both correctly rounded).

// `mode`: the step is not culled (the fill passes do nothing); the fragments sum every
// pushing bomb (the grid would not fit); or they read the grid. Keep in sync with
// `CULL_OFF`, `CULL_ALL`, `CULL_GRID` in crates/gpu/src/layout.rs.
const CULL_OFF: u32 = 0u;
const CULL_ALL: u32 = 1u;
const CULL_GRID: u32 = 2u;

// Keep in sync with `CullHeader` in crates/gpu/src/layout.rs (the header) and
// `CullParams::list_words` there (the regions of `items`, each `capacity` long):
// [0, P) the pushing bombs' indices in bomb order; from `capacity`, the global list
// (positions in the pushing list, ascending: summed by every fragment); from
// `2·capacity`, the gridded list (positions, ascending); from `3·capacity`, per pushing
// position 4 words: the sphere's centre and reach `R` as f32 bits.
struct CullLists {
    corner: vec3<f32>,
    inv_cell: f32,
    dims: vec3<u32>,
    mode: u32,
    pushing: u32,
    global: u32,
    gridded: u32,
    cells: u32,
    margin: f32,
    capacity: u32,
    // Planned steps so far whose entries would not fit (`CULL_ALL`): never reset, so
    // the host can tell after a batch (`GpuSimulation::grid_fallback_steps`).
    fallbacks: u32,
    _pad1: u32,
    items: array<u32>,
}

// Keep in sync with `CullParams` in crates/gpu/src/layout.rs: the host's choices.
struct CullParams {
    // `M` (`cull_margin` on the host): a fragment whose box is at most `M` wide per axis
    // reads one cell.
    margin: f32,
    // Steps with fewer pushing bombs are not culled; `0xffffffff`: never.
    min_bombs: u32,
    // Cells at most, and cell entries at most (the buffers' sizes).
    max_cells: u32,
    max_entries: u32,
    // Bombs the lists hold at most (the bomb buffer's capacity).
    capacity: u32,
    // Spheres whose box reaches `wide` times the mean `R + M` or more are global.
    wide: f32,
    _pad0: u32,
    _pad1: u32,
}

// Where the regions of `items` start.
fn global_at(capacity: u32) -> u32 {
    return capacity;
}
fn gridded_at(capacity: u32) -> u32 {
    return 2u * capacity;
}
fn spheres_at(capacity: u32) -> u32 {
    return 3u * capacity;
}

// Whether `x` has magnitude below 2^60 (so it is finite), tested on the bits: shader
// compilers may assume floats are finite.
fn bounded(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7fffffffu) < 0x5d800000u;
}

fn bounded3(v: vec3<f32>) -> bool {
    return bounded(v.x) && bounded(v.y) && bounded(v.z);
}

// Half the side of the box a bomb at `o` with reach `r` is entered over: `(r + M)` with
// a relative slack of 2^-10 (sqrt and the margin test round by a few ulp) and an
// absolute one of 2^-20·|o| (the box corners `o ± ext` round at the scale of `o`).
fn sphere_ext(o: vec3<f32>, r: f32, margin: f32) -> f32 {
    let big = max(max(abs(o.x), abs(o.y)), abs(o.z));
    return (r + margin) * 1.0009765625 + big * 9.5367431640625e-7 + 1e-30;
}

// The cell coordinate of `v` on one axis, clamped to the grid: monotone in `v`.
fn cell_coord(v: f32, corner: f32, inv_cell: f32, dim: u32) -> u32 {
    let f = floor((v - corner) * inv_cell);
    return u32(clamp(f, 0.0, f32(dim - 1u)));
}

fn cell_of(p: vec3<f32>, corner: vec3<f32>, inv_cell: f32, dims: vec3<u32>) -> vec3<u32> {
    return vec3<u32>(
        cell_coord(p.x, corner.x, inv_cell, dims.x),
        cell_coord(p.y, corner.y, inv_cell, dims.y),
        cell_coord(p.z, corner.z, inv_cell, dims.z),
    );
}

fn cell_index(c: vec3<u32>, dims: vec3<u32>) -> u32 {
    return (c.z * dims.y + c.y) * dims.x + c.x;
}
