// Fragments, pulled straight from the simulation's storage buffers (no vertex buffer):
// one chunk's blocks (shared/fragments.wesl, WESL feature `render`: bound read only in
// group 1); fragment indices are local to the chunk. With WESL feature `rotation` (rigid
// fragments, docs/model.md §5.3) the chunk's spin blocks are bound too and every fragment is
// drawn rotated about its centroid.

import package::render::common::{Lit, by_size, frame, key_visibility, light_terms, lit, size_color};
import package::render::prism::{HIDDEN_CLIP, prism_face, prism_hidden, prism_position, prism_vertex};
import package::shared::fragments::{LANES, rest_vertex, state_rows};
@if(rotation) import package::shared::fragments::SPIN_FLOATS;
import package::shared::pose::{Placed, Vertices, placed_fragment, shape_of};
@if(rotation) import package::shared::pose::rot_mul;

// Flat shading in the vertex shader: the lighting depends only on the fragment's plane
// (normal, side facing the camera) and its centroid, so the three vertices compute the
// same terms; the fragment shader only scales the key light by its shadow at the pixel.
// The side test at the centroid is exact: dot(n, eye - p) has the same sign for every
// point p of the plane.
struct FragmentOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat, either) base: vec3<f32>,
    // x: key, y: fill, z: specular (the terms of `Lit`).
    @location(1) @interpolate(flat, either) terms: vec3<f32>,
    // The plane's normal on the camera's side.
    @location(2) @interpolate(flat, either) normal: vec3<f32>,
    @location(3) world: vec3<f32>,
};

// The chunk's spin blocks, in the layout of shared/fragments.wesl (`SPIN_FLOATS` per
// block: q.x, q.y, q.z, q.w rows, then ℓ, unused here). Named apart from the kernels'
// `spin` binding, which lives in group 0.
@if(rotation) @group(1) @binding(2) var<storage, read> render_spin: array<f32>;

// The stored quaternion of lane `l` of block `b` (x, y, z, w; normalised by
// `placed_fragment`). Paper mode: fragments only translate, and `placed_fragment` does
// not read it.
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

@if(!rotation)
fn render_quat(b: u32, l: u32) -> vec4<f32> {
    return vec4<f32>(0.0, 0.0, 0.0, 1.0);
}

// The drawn fragment `f` of the chunk: its rest shape placed as the simulation places it
// (`placed_fragment`: corner j at `c + R(q̂)(r_j − m)`, or `r_j + x` in paper mode), and
// its face normal and rest area.
struct Drawn {
    pl: Placed,
    face: vec3<f32>,
    area: f32,
}

fn drawn_fragment(f: u32) -> Drawn {
    let b = f / LANES;
    let lane = f % LANES;
    let s = shape_of(rest_vertex(b, lane, 0u), rest_vertex(b, lane, 1u), rest_vertex(b, lane, 2u));
    let pl = placed_fragment(s, state_rows(b, lane, 0u), render_quat(b, lane));
    return Drawn(pl, face_normal(s.r0, s.r1, s.r2), 0.5 * length(cross(s.r1 - s.r0, s.r2 - s.r0)));
}

// The rest face normal for lighting, `(0, 1, 0)` for a degenerate triangle (the render's
// own, with the WGSL builtins: pictures are not the physics' bits).
fn face_normal(r0: vec3<f32>, r1: vec3<f32>, r2: vec3<f32>) -> vec3<f32> {
    let c = cross(r1 - r0, r2 - r0);
    let len = length(c);
    return select(vec3<f32>(0.0, 1.0, 0.0), c / len, len > 0.0);
}

// Corner `j` of the current vertices.
fn drawn_corner(v: Vertices, j: u32) -> vec3<f32> {
    var p = v.p0;
    if j == 1u {
        p = v.p1;
    } else if j == 2u {
        p = v.p2;
    }
    return p;
}

// `n` turned with the fragment: `R(q̂)·n`; paper mode, `n` itself.
@if(rotation)
fn turned(d: Drawn, n: vec3<f32>) -> vec3<f32> {
    return rot_mul(d.pl.pose.rot, n);
}

@if(!rotation)
fn turned(d: Drawn, n: vec3<f32>) -> vec3<f32> {
    return n;
}

// The face normal turned with the fragment, unit: `normalize(R(q̂)·n_rest)`; paper mode
// (as before docs/model.md §5, so paper-mode pictures stay bit for bit), `n_rest`.
@if(rotation)
fn turned_face(d: Drawn) -> vec3<f32> {
    return normalize(turned(d, d.face));
}

@if(!rotation)
fn turned_face(d: Drawn) -> vec3<f32> {
    return d.face;
}

// Draw with 3 vertices per fragment (vertex 3i + j is corner j of fragment i), or 24 as
// prisms (render/prism.wesl), lit at a point of the face (the centroid `c`, `m + x` in
// paper mode, when flat), in the scene's colour or the size ramp's.
@vertex
fn vs_fragments(@builtin(vertex_index) vi: u32) -> FragmentOut {
    let p = prism_vertex(vi);
    let d = drawn_fragment(p.fragment);
    var base = frame.fragment_color.rgb;
    if by_size() {
        base = size_color(d.area);
    }
    let face = prism_face(d, p);
    let v = normalize(frame.eye.xyz - face.point);
    var n = face.normal;
    if dot(n, v) < 0.0 {
        n = -n;
    }
    let l = light_terms(base, n, v, frame.fragment_color.a);
    let world = prism_position(d, p);
    var out: FragmentOut;
    out.base = l.base;
    out.terms = vec3<f32>(l.key, l.fill, l.spec);
    out.normal = n;
    out.world = world;
    out.clip = frame.view_proj * vec4<f32>(world, 1.0);
    if prism_hidden(p, face, v) {
        out.clip = HIDDEN_CLIP;
    }
    return out;
}

@fragment
fn fs_fragments(in: FragmentOut) -> @location(0) vec4<f32> {
    let l = Lit(in.base, in.terms.x, in.terms.y, in.terms.z);
    return vec4<f32>(lit(l, key_visibility(in.world, in.normal)), 1.0);
}

// The shadow pass: draw vertex `vi` (render/prism.wesl: flat or a prism) seen from the
// key light, a prism's faces turned away from the light dropped.
@vertex
fn vs_fragments_depth(@builtin(vertex_index) vi: u32) -> @builtin(position) vec4<f32> {
    let p = prism_vertex(vi);
    let d = drawn_fragment(p.fragment);
    if prism_hidden(p, prism_face(d, p), frame.key_light.xyz) {
        return HIDDEN_CLIP;
    }
    return frame.light_view_proj * vec4<f32>(prism_position(d, p), 1.0);
}
