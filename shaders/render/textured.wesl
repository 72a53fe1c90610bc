// Fragments with the source's look: base colour = material factor × texture at the
// interpolated UV, lit per pixel by the source's interpolated normals (rotated with the
// fragment with WESL feature `rotation`). Positions are placed exactly as in
// render/fragments.wesl. The per-corner attributes are one chunk's slices of the host's
// `Look` (corner j of local fragment i at index 3i + j, the draw's vertex index). Under
// `[render] color_by = "size"` the size ramp replaces the material and texture.

import package::render::common::{by_size, frame, key_visibility, light_terms, lit, size_color};
import package::render::fragments::{drawn_fragment, turned, turned_face};
import package::render::prism::{HIDDEN_CLIP, PrismVertex, prism_face, prism_hidden, prism_position, prism_vertex};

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
    // The size ramp's colour of the fragment (used only with `by_size()`).
    @location(4) @interpolate(flat, either) size: vec3<f32>,
};

// A draw vertex placed in the world: its position, the normal of its face and `n_src`
// turned with the fragment (shared with render/fragments.wesl: `drawn_fragment`), and
// whether its face is a prism's turned away from the camera. A prism's side is lit flat
// by its own normal: no source normal there.
struct LookCorner {
    world: vec3<f32>,
    face: vec3<f32>,
    normal: vec3<f32>,
    area: f32,
    hidden: bool,
};

fn look_corner(p: PrismVertex, n_src: vec3<f32>) -> LookCorner {
    let d = drawn_fragment(p.fragment);
    let face = prism_face(d, p);
    let world = prism_position(d, p);
    let hidden = prism_hidden(p, face, frame.eye.xyz - face.point);
    if p.face >= 2u {
        return LookCorner(world, face.normal, vec3<f32>(0.0), d.area, hidden);
    }
    return LookCorner(world, turned_face(d), turned(d, n_src), d.area, hidden);
}

// Draw vertex `vi` (render/prism.wesl) takes the attributes of its fragment's corner,
// index 3·fragment + corner (`vi` itself when flat).
@vertex
fn vs_textured(@builtin(vertex_index) vi: u32) -> LookOut {
    let pv = prism_vertex(vi);
    let a = 3u * pv.fragment + pv.corner;
    var n_src = vec3<f32>(0.0);
    if material.flags.y > 0.5 {
        n_src = vec3<f32>(look_normal[3u * a], look_normal[3u * a + 1u], look_normal[3u * a + 2u]);
    }
    let p = look_corner(pv, n_src);
    var out: LookOut;
    out.clip = select(frame.view_proj * vec4<f32>(p.world, 1.0), HIDDEN_CLIP, p.hidden);
    out.world = p.world;
    out.uv = select(vec2<f32>(0.0), look_uv[a], material.flags.x > 0.5);
    out.normal = p.normal;
    out.face = p.face;
    out.size = size_color(p.area);
    return out;
}

// Two-sided: the shading normal keeps its smooth direction relative to the fragment's
// plane and is put on the side of the plane the camera sees (never tested against the
// view direction itself, which would crease the silhouette).
@fragment
fn fs_textured(in: LookOut) -> @location(0) vec4<f32> {
    let texel = textureSample(base_color, base_sampler, in.uv);
    var base = select(material.factor.rgb * texel.rgb, frame.fragment_color.rgb, material.flags.z > 0.5);
    if by_size() {
        base = in.size;
    }
    let v = normalize(frame.eye.xyz - in.world);
    var n = in.face;
    let len = length(in.normal);
    if material.flags.y > 0.5 && len > 1e-6 {
        let s = in.normal / len;
        n = select(s, -s, dot(s, in.face) < 0.0);
    }
    var face = in.face;
    if dot(in.face, v) < 0.0 {
        n = -n;
        face = -face;
    }
    let l = light_terms(base, n, v, frame.fragment_color.a);
    return vec4<f32>(lit(l, key_visibility(in.world, face)), 1.0);
}
