// Fragments with the source's look: base colour = material factor × texture at the
// interpolated UV, lit per pixel by the source's interpolated normals (rotated with the
// fragment with WESL feature `rotation`). Positions are placed exactly as in
// render/fragments.wesl. The per-corner attributes are one chunk's slices of the host's
// `Look` (corner j of local fragment i at index 3i + j, the draw's vertex index).

import package::render::common::{frame, light};
import package::shared::fragments::{LANES, rest_vertex, state_rows};
@if(rotation) import package::shared::pose::{pose_of, rest_centroid, rot_mul};
@if(rotation) import package::render::fragments::render_quat;

// Keep in sync with `MaterialUniform` in crates/render/src/look.rs.
struct Material {
    // Linear RGBA base colour factor.
    factor: vec4<f32>,
    // x: 1 with texture coordinates; y: 1 with normals; z: 1 to take the scene's colour
    // (fragments without a material); w: unused.
    flags: vec4<f32>,
};

// Bound to a small unused buffer when the source has no UVs or no normals.
@group(2) @binding(0) var<storage, read> look_uv: array<vec2<f32>>;
@group(2) @binding(1) var<storage, read> look_normal: array<f32>;
@group(3) @binding(0) var<uniform> material: Material;
// A 1×1 white texture for materials without one.
@group(3) @binding(1) var base_color: texture_2d<f32>;
@group(3) @binding(2) var base_sampler: sampler;

struct LookOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) uv: vec2<f32>,
    // The source's normal, rotated (zero without normals).
    @location(2) normal: vec3<f32>,
    // The fragment's own plane normal, rotated.
    @location(3) @interpolate(flat, either) face: vec3<f32>,
};

// A corner placed in the world: its position, the face normal and `n_src` turned with
// the fragment.
struct Placed {
    world: vec3<f32>,
    face: vec3<f32>,
    normal: vec3<f32>,
};

fn face_normal(r0: vec3<f32>, r1: vec3<f32>, r2: vec3<f32>) -> vec3<f32> {
    let c = cross(r1 - r0, r2 - r0);
    let len = length(c);
    return select(vec3<f32>(0.0, 1.0, 0.0), c / len, len > 0.0);
}

fn corner(r0: vec3<f32>, r1: vec3<f32>, r2: vec3<f32>, j: u32) -> vec3<f32> {
    var r = r0;
    if j == 1u {
        r = r1;
    } else if j == 2u {
        r = r2;
    }
    return r;
}

// Paper mode: fragments only translate.
@if(!rotation)
fn place(b: u32, lane: u32, j: u32, n_src: vec3<f32>) -> Placed {
    let r0 = rest_vertex(b, lane, 0u);
    let r1 = rest_vertex(b, lane, 1u);
    let r2 = rest_vertex(b, lane, 2u);
    let x = state_rows(b, lane, 0u);
    return Placed(corner(r0, r1, r2, j) + x, face_normal(r0, r1, r2), n_src);
}

// Rigid fragments: corner j at c + R(q̂)(r_j − m), normals turned by R(q̂).
@if(rotation)
fn place(b: u32, lane: u32, j: u32, n_src: vec3<f32>) -> Placed {
    let r0 = rest_vertex(b, lane, 0u);
    let r1 = rest_vertex(b, lane, 1u);
    let r2 = rest_vertex(b, lane, 2u);
    let x = state_rows(b, lane, 0u);
    let m = rest_centroid(r0, r1, r2);
    let pose = pose_of(m, r0 - m, r1 - m, r2 - m, x, render_quat(b, lane));
    let world = pose.c + rot_mul(pose.rot, corner(r0, r1, r2, j) - m);
    let face = normalize(rot_mul(pose.rot, face_normal(r0, r1, r2)));
    return Placed(world, face, rot_mul(pose.rot, n_src));
}

@vertex
fn vs_textured(@builtin(vertex_index) vi: u32) -> LookOut {
    let f = vi / 3u;
    var n_src = vec3<f32>(0.0);
    if material.flags.y > 0.5 {
        n_src = vec3<f32>(look_normal[3u * vi], look_normal[3u * vi + 1u], look_normal[3u * vi + 2u]);
    }
    let p = place(f / LANES, f % LANES, vi % 3u, n_src);
    var out: LookOut;
    out.clip = frame.view_proj * vec4<f32>(p.world, 1.0);
    out.world = p.world;
    out.uv = select(vec2<f32>(0.0), look_uv[vi], material.flags.x > 0.5);
    out.normal = p.normal;
    out.face = p.face;
    return out;
}

// Two-sided: the shading normal keeps its smooth direction relative to the fragment's
// plane and is put on the side of the plane the camera sees (never tested against the
// view direction itself, which would crease the silhouette).
@fragment
fn fs_textured(in: LookOut) -> @location(0) vec4<f32> {
    let texel = textureSample(base_color, base_sampler, in.uv);
    let base = select(material.factor.rgb * texel.rgb, frame.fragment_color.rgb, material.flags.z > 0.5);
    let v = normalize(frame.eye.xyz - in.world);
    var n = in.face;
    let len = length(in.normal);
    if material.flags.y > 0.5 && len > 1e-6 {
        let s = in.normal / len;
        n = select(s, -s, dot(s, in.face) < 0.0);
    }
    if dot(in.face, v) < 0.0 {
        n = -n;
    }
    return vec4<f32>(light(base, n, v, frame.fragment_color.a), 1.0);
}
