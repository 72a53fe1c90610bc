//! Subdivision of triangles into `n²` fragments, exactly as SPEC §1.

use glam::Vec3;

use crate::fragments::Fragments;
use crate::mesh::Mesh;

/// The point `P(a, b) = (a/n)·A + (b/n)·B + ((n−a−b)/n)·C` of SPEC §1.
fn lattice_point(t: &[Vec3; 3], n: u32, a: u32, b: u32) -> Vec3 {
    let nf = n as f32;
    let [pa, pb, pc] = *t;
    pa * (a as f32 / nf) + pb * (b as f32 / nf) + pc * ((n - a - b) as f32 / nf)
}

/// Number of fragments a triangle becomes at level `n`.
pub fn fragments_per_triangle(n: u32) -> u64 {
    n as u64 * n as u64
}

/// Splits one triangle into its `n²` fragments: first the `n(n+1)/2` "up" ones
/// (`a` outer, `b` inner), then the `n(n−1)/2` "down" ones, all with the winding of
/// the parent. Calls `out` with each fragment's three vertices.
pub fn subdivide_triangle(t: &[Vec3; 3], n: u32, mut out: impl FnMut([Vec3; 3])) {
    for a in 0..n {
        for b in 0..n - a {
            out([
                lattice_point(t, n, a, b),
                lattice_point(t, n, a + 1, b),
                lattice_point(t, n, a, b + 1),
            ]);
        }
    }
    for a in 1..=n {
        for b in 1..=n - a {
            out([
                lattice_point(t, n, a, b),
                lattice_point(t, n, a - 1, b),
                lattice_point(t, n, a, b - 1),
            ]);
        }
    }
}

/// Subdivides every triangle of `mesh` at level `n ≥ 1`, in triangle order.
pub fn subdivide(mesh: &Mesh, n: u32) -> Fragments {
    let n = n.max(1);
    let mut tris = Vec::with_capacity(mesh.triangles.len() * (n * n) as usize);
    for t in &mesh.triangles {
        let t = t.map(|i| mesh.positions[i as usize]);
        subdivide_triangle(&t, n, |f| tris.push(f));
    }
    Fragments::from_triangles(&tris)
}
