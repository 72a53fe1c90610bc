// Fragments, pulled straight from the simulation's storage buffers (no vertex buffer):
// one chunk's blocks (shared/fragments.wesl, WESL feature `render`: bound read only in
// group 1); fragment indices are local to the chunk. With WESL feature `spin` (rigid
// fragments, SPEC §5.3) the chunk's spin blocks are bound too and every fragment is
// drawn rotated about its centroid.

import package::render::common::{frame, shade};
import package::shared::fragments::{LANES, rest_vertex, state_rows};

// Flat shading, all in the vertex shader: the colour depends only on the fragment's
// plane (normal, side facing the camera) and its centroid, so the three vertices compute
// the same value and the fragment shader only writes it. The side test at the centroid
// is exact: dot(n, eye - p) has the same sign for every point p of the plane.
struct FragmentOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat, either) color: vec3<f32>,
};

// Paper mode: fragments only translate, so the rest normal is the current one. (Kept
// as it was before SPEC §5, so paper-mode pictures stay bit for bit.)
// Draw with 3 vertices per fragment: vertex 3i + j is corner j of fragment i.
@if(!spin)
@vertex
fn vs_fragments(@builtin(vertex_index) vi: u32) -> FragmentOut {
    let f = vi / 3u;
    let j = vi % 3u;
    let b = f / LANES;
    let lane = f % LANES;
    let r0 = rest_vertex(b, lane, 0u);
    let r1 = rest_vertex(b, lane, 1u);
    let r2 = rest_vertex(b, lane, 2u);
    let x = state_rows(b, lane, 0u);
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

// The chunk's spin blocks. Keep in sync with `exploder_sim::fragments::SpinBlock`: per
// block 7 rows of LANES f32, q.x, q.y, q.z, q.w, then ℓ (unused here).
@if(spin) @group(1) @binding(2) var<storage, read> render_spin: array<f32>;
@if(spin) const RENDER_SPIN_FLOATS: u32 = 56u;

// R(q̂) for the stored quaternion of lane `l` of block `b`, normalised first (SPEC §5.1).
@if(spin)
fn render_rotation(b: u32, l: u32) -> mat3x3<f32> {
    let base = b * RENDER_SPIN_FLOATS + l;
    let raw = vec4<f32>(
        render_spin[base],
        render_spin[base + LANES],
        render_spin[base + 2u * LANES],
        render_spin[base + 3u * LANES],
    );
    let len = length(raw);
    let q = select(vec4<f32>(0.0, 0.0, 0.0, 1.0), raw / len, len > 0.0);
    let x = q.x;
    let y = q.y;
    let z = q.z;
    let w = q.w;
    // Columns of the row-major matrix pinned in SPEC §5.3.
    return mat3x3<f32>(
        vec3<f32>(1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + z * w), 2.0 * (x * z - y * w)),
        vec3<f32>(2.0 * (x * y - z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z + x * w)),
        vec3<f32>(2.0 * (x * z + y * w), 2.0 * (y * z - x * w), 1.0 - 2.0 * (x * x + y * y)),
    );
}

// Rigid fragments: corner j at c + R(q̂)(r_j − m), lit by the rotated normal R(q̂)·n_rest.
@if(spin)
@vertex
fn vs_fragments(@builtin(vertex_index) vi: u32) -> FragmentOut {
    let f = vi / 3u;
    let j = vi % 3u;
    let b = f / LANES;
    let lane = f % LANES;
    let r0 = rest_vertex(b, lane, 0u);
    let r1 = rest_vertex(b, lane, 1u);
    let r2 = rest_vertex(b, lane, 2u);
    let x = state_rows(b, lane, 0u);
    let c = cross(r1 - r0, r2 - r0);
    let len = length(c);
    let n_rest = select(vec3<f32>(0.0, 1.0, 0.0), c / len, len > 0.0);
    var r = r0;
    if j == 1u {
        r = r1;
    } else if j == 2u {
        r = r2;
    }
    let m = ((r0 + r1) + r2) * (1.0 / 3.0);
    let rot = render_rotation(b, lane);
    let centroid = m + x;
    var out: FragmentOut;
    let n = normalize(rot * n_rest);
    out.color = shade(frame.fragment_color.rgb, n, centroid, frame.fragment_color.a);
    out.clip = frame.view_proj * vec4<f32>(centroid + rot * (r - m), 1.0);
    return out;
}

@fragment
fn fs_fragments(in: FragmentOut) -> @location(0) vec4<f32> {
    return vec4<f32>(in.color, 1.0);
}
