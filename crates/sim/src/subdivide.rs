//! Subdivision of triangles into `n²` fragments, exactly as docs/model.md §1, and of their
//! texture coordinates and normals with the same barycentric weights ([`look`]).

pub mod adaptive;
pub mod look;
pub mod plan;

use std::ops::{Add, Mul};

use glam::Vec3;

use crate::fragments::Fragments;
use crate::mesh::Mesh;

pub use adaptive::{AdaptiveParams, AdaptivePlan, plan_adaptive};
pub use look::{Look, MaterialRun, subdivide_look};
pub use plan::SubdivisionPlan;

/// The weights `(a/n, b/n, (n−a−b)/n)` of the lattice point `P(a, b)` of docs/model.md §1.
pub fn lattice_weights(n: u32, a: u32, b: u32) -> [f32; 3] {
    let nf = n as f32;
    [a as f32 / nf, b as f32 / nf, (n - a - b) as f32 / nf]
}

/// `w0·A + w1·B + w2·C`, summed in that order: the one interpolation of positions and
/// of every corner attribute.
pub fn interpolate<T>(t: &[T; 3], w: [f32; 3]) -> T
where
    T: Copy + Mul<f32, Output = T> + Add<Output = T>,
{
    t[0] * w[0] + t[1] * w[1] + t[2] * w[2]
}

/// Number of fragments a triangle becomes at level `n`.
pub fn fragments_per_triangle(n: u32) -> u64 {
    n as u64 * n as u64
}

/// The lattice points `(a, b)` of each of a triangle's `n²` fragments, in fragment
/// order: first the `n(n+1)/2` "up" ones (`a` outer, `b` inner), then the `n(n−1)/2`
/// "down" ones, all with the winding of the parent.
pub fn fragment_lattice(n: u32, mut out: impl FnMut([(u32, u32); 3])) {
    for a in 0..n {
        for b in 0..n - a {
            out([(a, b), (a + 1, b), (a, b + 1)]);
        }
    }
    for a in 1..=n {
        for b in 1..=n - a {
            out([(a, b), (a - 1, b), (a, b - 1)]);
        }
    }
}

/// Splits one triangle into its `n²` fragments (in [`fragment_lattice`] order). Calls
/// `out` with each fragment's three vertices `P(a, b)`.
pub fn subdivide_triangle(t: &[Vec3; 3], n: u32, mut out: impl FnMut([Vec3; 3])) {
    fragment_lattice(n, |c| {
        out(c.map(|(a, b)| interpolate(t, lattice_weights(n, a, b))))
    });
}

/// Subdivides every triangle `t` of `mesh` at its level in `plan`, in triangle order
/// (`plan` has one level per triangle of `mesh`).
pub fn subdivide(mesh: &Mesh, plan: &SubdivisionPlan) -> Fragments {
    let mut tris = Vec::with_capacity(plan.fragment_count());
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let p = tri.map(|i| mesh.positions[i as usize]);
        subdivide_triangle(&p, plan.level(t), |f| tris.push(f));
    }
    Fragments::from_triangles(&tris)
}
