//! Ray casts for the mouse: against every current fragment triangle (Möller–Trumbore,
//! in parallel with rayon) to place bombs on the surface, and against bomb markers
//! to select and drag them.

use exploder_sim::Fragments;
use glam::Vec3;
use rayon::prelude::*;

/// A ray `origin + s·dir`, `s ≥ 0`, with `dir` of unit length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Start point.
    pub origin: Vec3,
    /// Unit direction.
    pub dir: Vec3,
}

impl Ray {
    /// The point at distance `s`.
    pub fn at(&self, s: f32) -> Vec3 {
        self.origin + self.dir * s
    }

    /// Where the ray meets the plane through `point` with normal `normal`, if ahead.
    pub fn plane(&self, point: Vec3, normal: Vec3) -> Option<f32> {
        let denom = self.dir.dot(normal);
        if denom.abs() < 1e-9 {
            return None;
        }
        let s = (point - self.origin).dot(normal) / denom;
        (s >= 0.0).then_some(s)
    }
}

/// Möller–Trumbore: the distance along `ray` to the triangle `(a, b, c)`, seen from
/// either side, or `None` when it misses.
pub fn ray_triangle(ray: &Ray, [a, b, c]: [Vec3; 3]) -> Option<f32> {
    let e1 = b - a;
    let e2 = c - a;
    let p = ray.dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / det;
    let s = ray.origin - a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = ray.dir.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t > 0.0).then_some(t)
}

/// Fragments per rayon task: enough to amortise the split.
const PICK_GRAIN: usize = 4096;

/// The nearest fragment the ray hits, with the distance: `(fragment, s)`. Ties go to
/// the lower index, so the answer does not depend on the thread count.
pub fn pick_fragment(ray: &Ray, fragments: &Fragments) -> Option<(usize, f32)> {
    (0..fragments.len())
        .into_par_iter()
        .with_min_len(PICK_GRAIN)
        .filter_map(|i| ray_triangle(ray, fragments.vertices(i)).map(|s| (i, s)))
        .min_by(|x, y| x.1.total_cmp(&y.1).then(x.0.cmp(&y.0)))
}

/// The distance along `ray` to the sphere, if it is hit (from outside or inside).
pub fn ray_sphere(ray: &Ray, centre: Vec3, radius: f32) -> Option<f32> {
    let oc = ray.origin - centre;
    let b = oc.dot(ray.dir);
    let c = oc.length_squared() - radius * radius;
    let disc = b * b - c;
    if disc < 0.0 {
        return None;
    }
    let r = disc.sqrt();
    let s = if -b - r >= 0.0 { -b - r } else { -b + r };
    (s >= 0.0).then_some(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangle_hits_and_misses() {
        let tri = [
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        let ray = Ray {
            origin: Vec3::new(0.0, 0.0, 5.0),
            dir: Vec3::NEG_Z,
        };
        assert_eq!(ray_triangle(&ray, tri), Some(5.0));
        let back = Ray {
            origin: Vec3::new(0.0, 0.0, -5.0),
            dir: Vec3::Z,
        };
        assert_eq!(ray_triangle(&back, tri), Some(5.0));
        let miss = Ray {
            origin: Vec3::new(2.0, 0.0, 5.0),
            dir: Vec3::NEG_Z,
        };
        assert_eq!(ray_triangle(&miss, tri), None);
    }

    #[test]
    fn nearest_fragment_wins() {
        let tri = |z: f32| {
            [
                Vec3::new(-1.0, -1.0, z),
                Vec3::new(1.0, -1.0, z),
                Vec3::new(0.0, 1.0, z),
            ]
        };
        let frags = Fragments::from_triangles(&[tri(-2.0), tri(1.0), tri(0.0)]);
        let ray = Ray {
            origin: Vec3::new(0.0, 0.0, 5.0),
            dir: Vec3::NEG_Z,
        };
        assert_eq!(pick_fragment(&ray, &frags), Some((1, 4.0)));
        assert_eq!(ray_sphere(&ray, Vec3::ZERO, 1.0), Some(4.0));
    }
}
