// Fragments, pulled straight from the simulation's storage buffers (no vertex buffer):
// one chunk's blocks (shared/fragments.wesl, WESL feature `render`: bound read only in
// group 1); fragment indices are local to the chunk.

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

// Draw with 3 vertices per fragment: vertex 3i + j is corner j of fragment i.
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
