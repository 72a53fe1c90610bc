// Colliders of any shape (docs/model.md §8): the watertight front-face segment test and
// the BVH walk. GPU twins of `segment_enters_triangle` (crates/sim/src/geometry.rs) and
// `slab_hits` / `Bvh::first_entry` (crates/sim/src/collider/bvh.rs), in their operation
// order, so both engines find the same entries. The shear (`Shear` of the step's `d`) is
// made on the host: the GPU does not divide for it.

// Keep in sync with `BvhNode` in crates/sim/src/collider/bvh.rs (32 bytes). Inner
// (`count & INNER`): left child next, right child `first`, split axis `count & 3`.
struct BvhNode {
    lo: vec3<f32>,
    first: u32,
    hi: vec3<f32>,
    count: u32,
}

// Keep in sync with `BvhTriangle` in crates/sim/src/collider/bvh.rs (48 bytes).
struct BvhTriangle {
    a: vec3<f32>,
    index: u32,
    b: vec3<f32>,
    pad0: u32,
    c: vec3<f32>,
    pad1: u32,
}

// `MAX_DEPTH`, `INNER` and `SLAB_SLACK` of bvh.rs: the host refuses deeper trees.
const BVH_MAX_DEPTH: u32 = 48u;
const BVH_INNER: u32 = 0x80000000u;
const SLAB_SLACK: f32 = 1e-6;

@group(0) @binding(10) var<storage, read> bvh_nodes: array<BvhNode>;
@group(0) @binding(11) var<storage, read> bvh_triangles: array<BvhTriangle>;

// `Shear` of the step's `d`: axes `kx, ky, kz`, `s = (d_kx/d_kz, d_ky/d_kz, 1/d_kz)` and
// `inv = 1/d` per axis (±inf where `d` is 0).
struct Shear {
    axes: vec3<u32>,
    s: vec3<f32>,
    inv: vec3<f32>,
}

// The first entry of a walk (`found` false: none) and the nodes whose box it tested.
struct Walk {
    found: bool,
    sigma: f32,
    triangle: u32,
    visited: u32,
}

fn is_infinite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7fffffffu) == 0x7f800000u;
}

// `segment_enters_triangle`: `σ ∈ [0, 1]` where `o + σ·d` enters the front face of
// (ta, tb, tc), or −1.
fn segment_enters(o: vec3<f32>, sh: Shear, ta: vec3<f32>, tb: vec3<f32>, tc: vec3<f32>) -> f32 {
    let kx = sh.axes.x;
    let ky = sh.axes.y;
    let kz = sh.axes.z;
    let a = ta - o;
    let b = tb - o;
    let c = tc - o;
    let ax = a[kx] - sh.s.x * a[kz];
    let ay = a[ky] - sh.s.y * a[kz];
    let bx = b[kx] - sh.s.x * b[kz];
    let by = b[ky] - sh.s.y * b[kz];
    let cx = c[kx] - sh.s.x * c[kz];
    let cy = c[ky] - sh.s.y * c[kz];
    let u = cx * by - cy * bx;
    let v = ax * cy - ay * cx;
    let w = bx * ay - by * ax;
    if (u < 0.0 || v < 0.0 || w < 0.0) {
        return -1.0;
    }
    let det = u + v + w;
    if (det == 0.0) {
        return -1.0;
    }
    let t = u * (sh.s.z * a[kz]) + v * (sh.s.z * b[kz]) + w * (sh.s.z * c[kz]);
    if (t < 0.0 || t > det) {
        return -1.0;
    }
    return t / det;
}

// `slab_hits`: whether `o + σ·d`, `σ ∈ [0, bound]`, meets node `n`'s box (with
// SLAB_SLACK); an axis where `d` is 0 has no slab, `o` must lie within the box there.
fn slab_hits(n: BvhNode, o: vec3<f32>, sh: Shear, bound: f32) -> bool {
    var near = 0.0;
    var far = bound;
    var inside = true;
    for (var k = 0u; k < 3u; k++) {
        let inv = sh.inv[k];
        if (is_infinite(inv)) {
            inside = inside && !(o[k] < n.lo[k] || o[k] > n.hi[k]);
            continue;
        }
        let t0 = (n.lo[k] - o[k]) * inv;
        let t1 = (n.hi[k] - o[k]) * inv;
        near = max(near, min(t0, t1));
        far = min(far, max(t0, t1));
    }
    return inside && near <= far + SLAB_SLACK;
}

// `Bvh::first_entry`: near child first (by the sign of `inv` on the split axis), boxes
// farther than the best entry so far skipped; ties to the smaller triangle index.
fn collider_walk(o: vec3<f32>, sh: Shear) -> Walk {
    var stack: array<u32, BVH_MAX_DEPTH>;
    var sp = 0u;
    var node = 0u;
    var out = Walk(false, 1.0, 0u, 0u);
    var bound = 1.0;
    loop {
        out.visited += 1u;
        let n = bvh_nodes[node];
        var descend = false;
        if (slab_hits(n, o, sh, bound)) {
            if ((n.count & BVH_INNER) != 0u) {
                var near = node + 1u;
                var far = n.first;
                if (sh.inv[n.count & 3u] < 0.0) {
                    near = n.first;
                    far = node + 1u;
                }
                stack[sp] = far;
                sp += 1u;
                node = near;
                descend = true;
            } else {
                for (var i = n.first; i < n.first + n.count; i++) {
                    let t = bvh_triangles[i];
                    let s = segment_enters(o, sh, t.a, t.b, t.c);
                    let better = !out.found || s < out.sigma
                        || (s == out.sigma && t.index < out.triangle);
                    if (s >= 0.0 && better) {
                        out = Walk(true, s, t.index, out.visited);
                        bound = s;
                    }
                }
            }
        }
        if (descend) {
            continue;
        }
        if (sp == 0u) {
            break;
        }
        sp -= 1u;
        node = stack[sp];
    }
    return out;
}
