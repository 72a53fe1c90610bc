// The fragment block layout of one chunk's buffers: the CPU's AoSoA blocks unchanged.
// Keep in sync with `exploder_sim::fragments::{RestBlock, StateBlock, SpinBlock,
// BodyBlock}`: fragment i is lane i % LANES of block i / LANES; a rest block is 9 rows
// of LANES f32 (row 3j + c is component c of rest vertex j), a state block 3 rows of x
// then 3 rows of u. With the rigid extensions (docs/model.md §5): a spin block is 8 rows, q's
// x, y, z, w, ℓ's x, y, z, then how often the angular speed cap or the turn limit acted
// (an f32 count, docs/model.md §5.6; rotation only); a body block 7 rows, s then J⁻¹'s xx, yy, zz, xy,
// xz, yz (rotation or mass ∝ area).

const LANES: u32 = 8u;
const REST_FLOATS: u32 = 72u;
const STATE_FLOATS: u32 = 48u;
const SPIN_FLOATS: u32 = 64u;
const BODY_FLOATS: u32 = 56u;

// Compute kernels bind the chunk in group 0; the render pipeline binds it read only in
// group 1 (vertex shaders cannot write storage).
@if(!render) @group(0) @binding(0) var<storage, read> rest: array<f32>;
@if(!render) @group(0) @binding(1) var<storage, read_write> state: array<f32>;
@if(render) @group(1) @binding(0) var<storage, read> rest: array<f32>;
@if(render) @group(1) @binding(1) var<storage, read> state: array<f32>;

// Rest vertex `j` of lane `l` of block `b`.
fn rest_vertex(b: u32, l: u32, j: u32) -> vec3<f32> {
    let base = b * REST_FLOATS + 3u * j * LANES + l;
    return vec3<f32>(rest[base], rest[base + LANES], rest[base + 2u * LANES]);
}

// Row `row` (0: x, 3: u) of lane `l` of state block `b`, as a vector.
fn state_rows(b: u32, l: u32, row: u32) -> vec3<f32> {
    let base = b * STATE_FLOATS + row * LANES + l;
    return vec3<f32>(state[base], state[base + LANES], state[base + 2u * LANES]);
}

// One fragment lane of the chunk: its rest vertices and state.
struct Lane {
    r0: vec3<f32>,
    r1: vec3<f32>,
    r2: vec3<f32>,
    x: vec3<f32>,
    u: vec3<f32>,
}

// A fragment's state after a step.
struct Stepped {
    x: vec3<f32>,
    u: vec3<f32>,
}

fn load_lane(i: u32) -> Lane {
    let b = i / LANES;
    let l = i % LANES;
    return Lane(
        rest_vertex(b, l, 0u),
        rest_vertex(b, l, 1u),
        rest_vertex(b, l, 2u),
        state_rows(b, l, 0u),
        state_rows(b, l, 3u),
    );
}

// Writes the state of fragment lane `i`.
@if(!render)
fn store_state(i: u32, x: vec3<f32>, u: vec3<f32>) {
    let sb = (i / LANES) * STATE_FLOATS + i % LANES;
    state[sb] = x.x;
    state[sb + LANES] = x.y;
    state[sb + 2u * LANES] = x.z;
    state[sb + 3u * LANES] = u.x;
    state[sb + 4u * LANES] = u.y;
    state[sb + 5u * LANES] = u.z;
}

// The same buffers seen as vec4 rows, half a block row each: a block is REST_QUADS and
// STATE_QUADS of them, row r of lanes 4h … 4h + 3 at 2r + h.
const REST_QUADS: u32 = 18u;
const STATE_QUADS: u32 = 12u;
@if(!render) @group(0) @binding(0) var<storage, read> rest_quads: array<vec4<f32>>;
@if(!render) @group(0) @binding(1) var<storage, read_write> state_quads: array<vec4<f32>>;

// Fragment lane `i` of the chunk, read through the row view.
@if(!render)
fn load_lane_rows(i: u32) -> Lane {
    let b = i / LANES;
    let half = (i % LANES) / 4u;
    let c = i % 4u;
    var v: array<f32, 15>;
    for (var r = 0u; r < 9u; r++) {
        v[r] = rest_quads[b * REST_QUADS + r * 2u + half][c];
    }
    for (var r = 0u; r < 6u; r++) {
        v[9u + r] = state_quads[b * STATE_QUADS + r * 2u + half][c];
    }
    return Lane(
        vec3<f32>(v[0], v[1], v[2]),
        vec3<f32>(v[3], v[4], v[5]),
        vec3<f32>(v[6], v[7], v[8]),
        vec3<f32>(v[9], v[10], v[11]),
        vec3<f32>(v[12], v[13], v[14]),
    );
}

// Writes the state of fragment lane `i` through the row view.
@if(!render)
fn store_lane_rows(i: u32, st: Stepped) {
    let at = (i / LANES) * STATE_QUADS + ((i % LANES) / 4u);
    let c = i % 4u;
    state_quads[at][c] = st.x.x;
    state_quads[at + 2u][c] = st.x.y;
    state_quads[at + 4u][c] = st.x.z;
    state_quads[at + 6u][c] = st.u.x;
    state_quads[at + 8u][c] = st.u.y;
    state_quads[at + 10u][c] = st.u.z;
}

// The rigid kernels' blocks (docs/model.md §5). `body` may be a single block of `s = 1` (mass
// uniform, rotation off: no per-fragment constants are stored), so its block index is
// clamped to what it holds.
@if(!render) @group(0) @binding(9) var<storage, read_write> spin: array<f32>;
@if(!render) @group(0) @binding(10) var<storage, read> body: array<f32>;

// Orientation `q` (x, y, z, w), angular momentum `ℓ` and cap count of fragment lane `i`.
struct Spin {
    q: vec4<f32>,
    l: vec3<f32>,
    capped: f32,
}

@if(!render)
fn load_spin(i: u32) -> Spin {
    let base = (i / LANES) * SPIN_FLOATS + i % LANES;
    return Spin(
        vec4<f32>(spin[base], spin[base + LANES], spin[base + 2u * LANES], spin[base + 3u * LANES]),
        vec3<f32>(spin[base + 4u * LANES], spin[base + 5u * LANES], spin[base + 6u * LANES]),
        spin[base + 7u * LANES],
    );
}

@if(!render)
fn store_spin(i: u32, sp: Spin) {
    let base = (i / LANES) * SPIN_FLOATS + i % LANES;
    spin[base] = sp.q.x;
    spin[base + LANES] = sp.q.y;
    spin[base + 2u * LANES] = sp.q.z;
    spin[base + 3u * LANES] = sp.q.w;
    spin[base + 4u * LANES] = sp.l.x;
    spin[base + 5u * LANES] = sp.l.y;
    spin[base + 6u * LANES] = sp.l.z;
    spin[base + 7u * LANES] = sp.capped;
}

// The constants of fragment lane `i`: `s`, then J⁻¹ as (xx, yy, zz) and (xy, xz, yz).
struct BodyConsts {
    s: f32,
    jd: vec3<f32>,
    jo: vec3<f32>,
}

@if(!render)
fn load_body(i: u32) -> BodyConsts {
    let b = min(i / LANES, arrayLength(&body) / BODY_FLOATS - 1u);
    let base = b * BODY_FLOATS + i % LANES;
    return BodyConsts(
        body[base],
        vec3<f32>(body[base + LANES], body[base + 2u * LANES], body[base + 3u * LANES]),
        vec3<f32>(body[base + 4u * LANES], body[base + 5u * LANES], body[base + 6u * LANES]),
    );
}
