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
