//! Geometric queries on triangles, shared by the contacts: the closest point of a
//! triangle to a point (the ball contact of docs/model.md §4).

use glam::Vec3;

/// Which feature of a triangle the closest point lies on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Region {
    /// Inside the face.
    Face,
    /// On edge `i` (0: v0→v1, 1: v1→v2, 2: v2→v0), strictly between its ends.
    Edge(u8),
    /// At vertex `i`.
    Vertex(u8),
}

/// The closest point `Q` of triangle `tri` (unit normal `n`) to `p`, with its region
/// and the in-plane distance `e` from `p`'s projection to `Q` (paper §3.3 steps 1–3).
pub fn closest_point_on_triangle(p: Vec3, tri: &[Vec3; 3], n: Vec3) -> (Vec3, Region, f32) {
    let [a, b, c] = *tri;
    let proj = p - n * (p - a).dot(n);
    let inside = (b - a).cross(proj - a).dot(n) >= 0.0
        && (c - b).cross(proj - b).dot(n) >= 0.0
        && (a - c).cross(proj - c).dot(n) >= 0.0;
    if inside {
        return (proj, Region::Face, 0.0);
    }
    let mut best = (Vec3::ZERO, Region::Face, f32::INFINITY);
    for (i, (s, e)) in [(a, b), (b, c), (c, a)].into_iter().enumerate() {
        let d = e - s;
        let t = ((p - s).dot(d) / d.dot(d)).clamp(0.0, 1.0);
        let q = s + d * t;
        let dist2 = (q - p).length_squared();
        if dist2 < best.2 {
            let region = if t <= 0.0 {
                Region::Vertex(i as u8)
            } else if t >= 1.0 {
                Region::Vertex(((i + 1) % 3) as u8)
            } else {
                Region::Edge(i as u8)
            };
            best = (q, region, dist2);
        }
    }
    let (q, region, _) = best;
    (q, region, (proj - q).length())
}

/// A segment `o + σ·d`, `σ ∈ [0, 1]`, prepared for the watertight segment–triangle test
/// (Woop, Benthin and Wald, "Watertight Ray/Triangle Intersection", JCGT 2013): the axis
/// `kz` where `|d|` is largest, the other two in an order that keeps the winding, and the
/// shear that maps `d` onto `kz`. Every fragment of a collider step shares `d`, so this is
/// made once per step on the host and the GPU takes the same numbers as uniforms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shear {
    /// `[kx, ky, kz]`.
    pub axes: [usize; 3],
    /// `(d_kx/d_kz, d_ky/d_kz, 1/d_kz)`.
    pub s: [f32; 3],
    /// `1/d` per axis (`±inf` where `d` is 0), for the slab test of the BVH walk.
    pub inv: [f32; 3],
}

impl Shear {
    /// The shear of direction `d`, or `None` when `d` is zero or not finite.
    pub fn of(d: Vec3) -> Option<Shear> {
        if !d.is_finite() || d == Vec3::ZERO {
            return None;
        }
        let a = d.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let (mut kx, mut ky) = ((kz + 1) % 3, (kz + 2) % 3);
        if d[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        Some(Shear {
            axes: [kx, ky, kz],
            s: [d[kx] / d[kz], d[ky] / d[kz], 1.0 / d[kz]],
            inv: [1.0 / d.x, 1.0 / d.y, 1.0 / d.z],
        })
    }
}

/// Where segment `o + σ·d` ([`Shear`] of `d`) enters triangle `tri` through its front
/// face (the side its winding's normal `(b − a) × (c − a)` points to): `σ ∈ [0, 1]`, or
/// `None`. Watertight: a segment through an edge or vertex shared by two front faces
/// enters at least one of them. Back faces are never entered, so a point that starts
/// inside a closed, outward-wound collider is never hit (docs/model.md §8).
pub fn segment_enters_triangle(o: Vec3, sh: &Shear, tri: &[Vec3; 3]) -> Option<f32> {
    let [kx, ky, kz] = sh.axes;
    let [sx, sy, sz] = sh.s;
    let (a, b, c) = (tri[0] - o, tri[1] - o, tri[2] - o);
    let (ax, ay) = (a[kx] - sx * a[kz], a[ky] - sy * a[kz]);
    let (bx, by) = (b[kx] - sx * b[kz], b[ky] - sy * b[kz]);
    let (cx, cy) = (c[kx] - sx * c[kz], c[ky] - sy * c[kz]);
    let u = cx * by - cy * bx;
    let v = ax * cy - ay * cx;
    let w = bx * ay - by * ax;
    // Seen along `d`, a front face winds counter-clockwise: all three edge functions ≥ 0.
    if u < 0.0 || v < 0.0 || w < 0.0 {
        return None;
    }
    let det = u + v + w;
    if det == 0.0 {
        return None;
    }
    let t = u * (sz * a[kz]) + v * (sz * b[kz]) + w * (sz * c[kz]);
    // σ = t/det ∈ [0, 1] with det > 0.
    if t < 0.0 || t > det {
        return None;
    }
    Some(t / det)
}
