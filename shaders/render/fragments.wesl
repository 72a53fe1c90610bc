// Fragments, pulled straight from the simulation's storage buffers (no vertex buffer):
// one chunk's blocks (shared/fragments.wesl, WESL feature `render`: bound read only in
// group 1); fragment indices are local to the chunk. With WESL feature `rotation` (rigid
// fragments, docs/model.md §5.3) the chunk's spin blocks are bound too and every fragment is
// drawn rotated about its centroid.

import package::render::common::{frame, shade};
import package::shared::fragments::{LANES, SPIN_FLOATS, rest_vertex, state_rows};
@if(rotation) import package::shared::pose::{pose_of, rest_centroid, rot_mul};

// Flat shading, all in the vertex shader: the colour depends only on the fragment's
// plane (normal, side facing the camera) and its centroid, so the three vertices compute
// the same value and the fragment shader only writes it. The side test at the centroid
// is exact: dot(n, eye - p) has the same sign for every point p of the plane.
struct FragmentOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat, either) color: vec3<f32>,
};

// Paper mode: fragments only translate, so the rest normal is the current one. (Kept
// as it was before docs/model.md §5, so paper-mode pictures stay bit for bit.)
// Draw with 3 vertices per fragment: vertex 3i + j is corner j of fragment i.
@if(!rotation)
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

// The chunk's spin blocks, in the layout of shared/fragments.wesl (`SPIN_FLOATS` per
// block: q.x, q.y, q.z, q.w rows, then ℓ, unused here). Named apart from the kernels'
// `spin` binding, which lives in group 0.
@if(rotation) @group(1) @binding(2) var<storage, read> render_spin: array<f32>;

// The stored quaternion of lane `l` of block `b` (x, y, z, w; normalised by `pose_of`).
@if(rotation)
fn render_quat(b: u32, l: u32) -> vec4<f32> {
    let base = b * SPIN_FLOATS + l;
    return vec4<f32>(
        render_spin[base],
        render_spin[base + LANES],
        render_spin[base + 2u * LANES],
        render_spin[base + 3u * LANES],
    );
}

// Rigid fragments: corner j at c + R(q̂)(r_j − m), lit by the rotated normal R(q̂)·n_rest.
@if(rotation)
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
    let m = rest_centroid(r0, r1, r2);
    let pose = pose_of(m, r0 - m, r1 - m, r2 - m, x, render_quat(b, lane));
    var out: FragmentOut;
    let n = normalize(rot_mul(pose.rot, n_rest));
    out.color = shade(frame.fragment_color.rgb, n, pose.c, frame.fragment_color.a);
    out.clip = frame.view_proj * vec4<f32>(pose.c + rot_mul(pose.rot, r - m), 1.0);
    return out;
}

@fragment
fn fs_fragments(in: FragmentOut) -> @location(0) vec4<f32> {
    return vec4<f32>(in.color, 1.0);
}
