//! Colliders of any shape (docs/model.md §8): a triangle mesh moving at constant velocity
//! that spawns a bomb at each fragment centroid it sweeps over. The shape lives in its own
//! frame (centred at its bounding-box centre, scaled to its bounding radius) in a BVH
//! ([`bvh`]); the contact pass is [`crate::collider_contact`].

pub mod bvh;
pub mod shapes;

use std::sync::Arc;

use glam::Vec3;

use crate::bomb::SpawnLaw;
use crate::geometry::Shear;
use crate::mesh::Mesh;
use bvh::{Bvh, BvhError, DEFAULT_SPLIT, MAX_DEPTH};

/// A collider's triangles in its own frame, and their BVH.
#[derive(Clone, Debug, PartialEq)]
pub struct ColliderShape {
    /// Triangles in the collider mesh's order, outward-wound.
    pub triangles: Vec<[Vec3; 3]>,
    /// The BVH over them.
    pub bvh: Bvh,
    /// Whether the mesh was wound inside out (negative signed volume) and was turned.
    pub flipped: bool,
}

impl ColliderShape {
    /// The shape of `mesh` centred at its bounding-box centre and scaled to bounding
    /// radius `radius`. A mesh wound inside out is turned, so that "front" is outside.
    pub fn from_mesh(mesh: &Mesh, radius: f32) -> Result<ColliderShape, BvhError> {
        let (lo, hi) = mesh.bounds();
        let centre = (lo + hi) * 0.5;
        let r = mesh.bounding_radius();
        let scale = if r > 0.0 { radius / r } else { 1.0 };
        let triangles: Vec<[Vec3; 3]> = mesh
            .triangles
            .iter()
            .map(|t| t.map(|i| (mesh.positions[i as usize] - centre) * scale))
            .collect();
        Self::from_triangles(triangles)
    }

    /// The shape of `triangles`, already in the collider's frame.
    pub fn from_triangles(mut triangles: Vec<[Vec3; 3]>) -> Result<ColliderShape, BvhError> {
        let flipped = signed_volume(&triangles) < 0.0;
        if flipped {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }
        let bvh = Bvh::build(&triangles, DEFAULT_SPLIT, MAX_DEPTH)?;
        Ok(ColliderShape {
            triangles,
            bvh,
            flipped,
        })
    }
}

/// Six times the signed volume the triangles enclose about the origin (positive for a
/// closed, outward-wound mesh).
fn signed_volume(tris: &[[Vec3; 3]]) -> f64 {
    tris.iter()
        .map(|[a, b, c]| a.as_dvec3().dot(b.as_dvec3().cross(c.as_dvec3())))
        .sum()
}

/// A collider (`[[collider]]`, docs/model.md §8): its shape, its centre
/// `X(t) = X_0 + v·(t − t_0)` from `t_0` on, and how it spawns bombs.
#[derive(Clone, Debug, PartialEq)]
pub struct Collider {
    /// Triangles and BVH, shared by every copy of the simulation.
    pub shape: Arc<ColliderShape>,
    /// Centre `X_0` at `t_0`.
    pub position: Vec3,
    /// Constant velocity `v`.
    pub velocity: Vec3,
    /// Time `t_0` from which the collider exists.
    pub start: f32,
    /// Exponent `k`, duration, attenuation and expansion of the spawned bombs.
    pub k: f32,
    /// Duration `ε_c` of the spawned bombs.
    pub duration: f32,
    /// `a_0, b_0, c_0`.
    pub abc: [f32; 3],
    /// `p_0`.
    pub expansion: f32,
}

/// What a collider sweeps in one step from `t` to `t + h`: in its frame a centroid `c`
/// moves along `o + σ·d` with `o = c − X(t)` and `d = X(t) − X(t + h)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sweep {
    /// `X(t)`.
    pub from: Vec3,
    /// `d = X(t) − X(t + h)`.
    pub d: Vec3,
    /// The shear of `d` for the segment test.
    pub shear: Shear,
}

impl Collider {
    /// Centre `X(t)`, or `None` before `t_0`.
    pub fn centre(&self, t: f32) -> Option<Vec3> {
        (t >= self.start).then(|| self.position + self.velocity * (t - self.start))
    }

    /// The sweep of the step from `t` to `t1`: only steps that start at or after `t_0`
    /// sweep, and a collider at rest sweeps nothing.
    pub fn sweep(&self, t: f32, t1: f32) -> Option<Sweep> {
        let from = self.centre(t)?;
        let to = self.centre(t1)?;
        let d = from - to;
        Some(Sweep {
            from,
            d,
            shear: Shear::of(d)?,
        })
    }

    /// How its contacts spawn bombs.
    pub fn spawn_law(&self) -> SpawnLaw {
        SpawnLaw {
            velocity: self.velocity,
            k: self.k,
            duration: self.duration,
            abc: self.abc,
            expansion: self.expansion,
        }
    }

    /// The shape's triangles placed at time `t` (for drawing and export), or `None`
    /// before `t_0`.
    pub fn triangles_at(&self, t: f32) -> Option<Vec<[Vec3; 3]>> {
        let c = self.centre(t)?;
        Some(
            self.shape
                .triangles
                .iter()
                .map(|tri| tri.map(|p| p + c))
                .collect(),
        )
    }
}
