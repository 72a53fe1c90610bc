// Fragments, pulled straight from the simulation's storage buffers (no vertex buffer).
//
// Layout (keep in sync with RestBlock / StateBlock in crates/sim/src/fragments.rs):
// fragment i lives in block i / 8, lane i % 8; a rest block is 9 rows of 8 f32 (row 3j + c
// is component c of rest vertex j), a state block is 3 rows of x then 3 rows of u.
// The buffers bound here hold one chunk; fragment indices are local to it.

const LANES: u32 = 8u;
const REST_FLOATS: u32 = 72u;
const STATE_FLOATS: u32 = 48u;

@group(1) @binding(0) var<storage, read> rest: array<f32>;
@group(1) @binding(1) var<storage, read> state: array<f32>;

// Flat shading, all in the vertex shader: the colour depends only on the fragment's
// plane (normal, side facing the camera) and its centroid, so the three vertices compute
// the same value and the fragment shader only writes it. The side test at the centroid
// is exact: dot(n, eye - p) has the same sign for every point p of the plane.
struct FragmentOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat, either) color: vec3<f32>,
};

fn rest_vertex(base: u32, j: u32) -> vec3<f32> {
    let row = base + 3u * j * LANES;
    return vec3<f32>(rest[row], rest[row + LANES], rest[row + 2u * LANES]);
}

// Draw with 3 vertices per fragment: vertex 3i + j is corner j of fragment i.
@vertex
fn vs_fragments(@builtin(vertex_index) vi: u32) -> FragmentOut {
    let f = vi / 3u;
    let j = vi % 3u;
    let lane = f % LANES;
    let rb = (f / LANES) * REST_FLOATS + lane;
    let sb = (f / LANES) * STATE_FLOATS + lane;
    let r0 = rest_vertex(rb, 0u);
    let r1 = rest_vertex(rb, 1u);
    let r2 = rest_vertex(rb, 2u);
    let x = vec3<f32>(state[sb], state[sb + LANES], state[sb + 2u * LANES]);
    // Paper mode: fragments only translate, so the rest normal is the current one.
    let c = cross(r1 - r0, r2 - r0);
    let len = length(c);
    let n = select(vec3<f32>(0.0, 1.0, 0.0), c / len, len > 0.0);
    var r = r0;
    if j == 1u {
        r = r1;
    } else if j == 2u {
        r = r2;
    }
    var out: FragmentOut;
    let centroid = (r0 + r1 + r2) * (1.0 / 3.0) + x;
    out.color = shade(frame.fragment_color.rgb, n, centroid, frame.fragment_color.a);
    out.clip = frame.view_proj * vec4<f32>(r + x, 1.0);
    return out;
}

@fragment
fn fs_fragments(in: FragmentOut) -> @location(0) vec4<f32> {
    return vec4<f32>(in.color, 1.0);
}
