// Fragment thickness (`[render] thickness`, `frame.thickness.x`): with a thickness > 0
// each fragment is drawn as a prism of 24 vertices (8 triangles: the two caps at
// ±thickness/2 along its turned face normal, then two triangles per side, edge e from
// corner e to corner e + 1); with 0 as the flat triangle of 3 vertices, with exactly the
// arithmetic of a flat fragment, so frames stay bit for bit. The draw's vertex index is
// decoded here (no vertex buffer). Used by render/fragments.wesl, render/textured.wesl
// and the shadow pass.

import package::render::common::frame;
import package::render::fragments::{Drawn, drawn_corner, drawn_fragment, turned_face};

// True when fragments are drawn as prisms.
fn prism_on() -> bool {
    return frame.thickness.x > 0.0;
}

// Draw vertices per fragment: 24 as prisms, 3 flat. Keep in sync with
// `vertices_per_fragment` in crates/render/src/renderer.rs.
fn vertices_per_fragment() -> u32 {
    return select(3u, 24u, prism_on());
}

// Draw vertex `vi` decoded: local fragment, which of its corners (the per-corner
// attributes sit at 3·fragment + corner), the cap it lies on (+1 along the normal, −1
// opposite, 0 flat) and the face of the triangle (0: the + cap, 1: the − cap, 2 + e:
// the side of edge e), the same for the triangle's three vertices.
struct PrismVertex {
    fragment: u32,
    corner: u32,
    cap: f32,
    face: u32,
}

fn prism_vertex(vi: u32) -> PrismVertex {
    if !prism_on() {
        return PrismVertex(vi / 3u, vi % 3u, 0.0, 0u);
    }
    let k = vi % 24u;
    let t = k / 3u;
    let c = k % 3u;
    var out = PrismVertex(vi / 24u, c, 1.0, t);
    if t == 1u {
        // The − cap, wound the other way round (outward), corners 0, 2, 1.
        out.corner = (3u - c) % 3u;
        out.cap = -1.0;
    } else if t >= 2u {
        // Side quad of edge e (corners a → b): (a+, b+, b−) then (a+, b−, a−).
        let e = (t - 2u) / 2u;
        let second = (t - 2u) % 2u == 1u;
        let on_b = c == 1u || (c == 2u && !second);
        let minus = c == 2u || (c == 1u && second);
        out.corner = select(e, (e + 1u) % 3u, on_b);
        out.cap = select(1.0, -1.0, minus);
        out.face = 2u + e;
    }
    return out;
}

// Where draw vertex `p` of the drawn fragment `d` lies: its corner, moved by
// cap·thickness/2 along the turned face normal; flat, the corner itself.
fn prism_position(d: Drawn, p: PrismVertex) -> vec3<f32> {
    let corner = drawn_corner(d.pl.v, p.corner);
    if p.cap == 0.0 {
        return corner;
    }
    return corner + turned_face(d) * (0.5 * frame.thickness.x * p.cap);
}

// The plane of the face a draw vertex lies on: its unit normal and one point of it.
struct PrismFace {
    normal: vec3<f32>,
    point: vec3<f32>,
}

// Caps (and flat fragments) keep the turned face normal, the point on a cap its centroid;
// a side has its own outward normal `(b − a) × n` (the corners wind counter-clockwise
// about n), the point its edge's midpoint. A side of a degenerate edge takes n.
fn prism_face(d: Drawn, p: PrismVertex) -> PrismFace {
    let n = turned_face(d);
    if p.cap == 0.0 {
        return PrismFace(n, d.pl.pose.c);
    }
    let half = 0.5 * frame.thickness.x;
    if p.face < 2u {
        return PrismFace(n, d.pl.pose.c + n * (half * select(-1.0, 1.0, p.face == 0u)));
    }
    let e = p.face - 2u;
    let a = drawn_corner(d.pl.v, e);
    let b = drawn_corner(d.pl.v, (e + 1u) % 3u);
    let s = cross(b - a, n);
    let len = length(s);
    return PrismFace(select(n, s / len, len > 0.0), 0.5 * (a + b));
}

// A prism is closed and convex, so a face turned away from the viewer is always hidden
// behind its own front faces: true for such a face, seen along `toward` (from the face
// toward the viewer). Flat fragments are two-sided: never.
fn prism_hidden(p: PrismVertex, face: PrismFace, toward: vec3<f32>) -> bool {
    if p.cap == 0.0 {
        return false;
    }
    let outward = select(face.normal, -face.normal, p.face == 1u);
    return dot(outward, toward) < 0.0;
}

// Where a hidden face's vertices go: behind the near plane (z < 0), so the whole triangle
// (its three vertices share the face) is clipped before it is rasterised. The draw keeps
// one pipeline for flat and thick fragments, which must stay two-sided.
const HIDDEN_CLIP: vec4<f32> = vec4<f32>(0.0, 0.0, -1.0, 1.0);
