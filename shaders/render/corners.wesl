// Fragments from a vertex buffer of their current corners (the vertex-buffer draw path,
// for adapters whose vertex stage cannot read storage buffers, such as WebGL2): no
// storage, no compute, the frame uniforms only. Flat shaded like render/fragments.wesl,
// unshadowed (the shadow pass reads storage buffers), always flat triangles.

import package::render::common::{Lit, by_size, frame, light_terms, lit, size_color};

struct CornerIn {
    // The corner's current position.
    @location(0) position: vec3<f32>,
    // xyz: the fragment's current unit face normal; w: its area (the size ramp's input).
    @location(1) face: vec4<f32>,
    // The fragment's current centroid: the point it is lit at, as the main path does.
    @location(2) centroid: vec3<f32>,
};

// The three corners of a fragment compute the same terms (the same attributes apart
// from the position), so either vertex may provoke: flat works in GLSL ES 3.0.
struct CornerOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) @interpolate(flat, either) base: vec3<f32>,
    // x: key, y: fill, z: specular (the terms of `Lit`).
    @location(1) @interpolate(flat, either) terms: vec3<f32>,
};

@vertex
fn vs_corners(in: CornerIn) -> CornerOut {
    var base = frame.fragment_color.rgb;
    if by_size() {
        base = size_color(in.face.w);
    }
    let v = normalize(frame.eye.xyz - in.centroid);
    var n = in.face.xyz;
    if dot(n, v) < 0.0 {
        n = -n;
    }
    let l = light_terms(base, n, v, frame.fragment_color.a);
    var out: CornerOut;
    out.base = l.base;
    out.terms = vec3<f32>(l.key, l.fill, l.spec);
    out.clip = frame.view_proj * vec4<f32>(in.position, 1.0);
    return out;
}

@fragment
fn fs_corners(in: CornerOut) -> @location(0) vec4<f32> {
    return vec4<f32>(lit(Lit(in.base, in.terms.x, in.terms.y, in.terms.z), 1.0), 1.0);
}
