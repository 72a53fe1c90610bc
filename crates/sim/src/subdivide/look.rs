//! The source's look per fragment corner: texture coordinates and normals subdivided with
//! the same lattice weights as the positions (docs/model.md §1), and which material each fragment
//! has. Built once on the host, next to the fragments; the simulation never reads it
//! (the renderer and exporters do).

use std::ops::Range;

use glam::Vec3;

use super::plan::SubdivisionPlan;
use super::{fragment_lattice, interpolate, lattice_weights};
use crate::mesh::{Material, Mesh, NO_MATERIAL};

/// Per-fragment-corner attributes (corner `j` of fragment `i` at index `3i + j`, the
/// fragments in [`super::subdivide`] order) and materials. Each list exists only when
/// the source has that attribute.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Look {
    /// Texture coordinates, glTF convention (origin at the image's top left, `v` down).
    pub uv: Option<Vec<[f32; 2]>>,
    /// Unit normals at rest, world space (after `normalize`: it only scales uniformly).
    /// A corner whose interpolated source normal is zero takes the fragment's face normal.
    pub normal: Option<Vec<[f32; 3]>>,
    /// The materials [`Look::runs`] refer to.
    pub materials: Vec<Material>,
    /// Consecutive fragments of one material, covering every fragment in order; empty
    /// when the source has no materials (every fragment in the scene's colour).
    pub runs: Vec<MaterialRun>,
}

/// Fragments `fragments` all have material `material` (`None`: the scene's colour).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MaterialRun {
    /// Fragment indices.
    pub fragments: Range<usize>,
    /// Index into [`Look::materials`].
    pub material: Option<usize>,
}

/// Bytes per fragment of a look with texture coordinates and/or normals (for memory
/// budgets).
pub fn look_bytes_per_fragment(uv: bool, normal: bool) -> usize {
    3 * (usize::from(uv) * 8 + usize::from(normal) * 12)
}

impl Look {
    /// The material of fragment `i` (`None`: the scene's colour).
    pub fn material_of(&self, i: usize) -> Option<&Material> {
        let r = self.runs.partition_point(|r| r.fragments.end <= i);
        let run = self.runs.get(r).filter(|r| r.fragments.contains(&i))?;
        self.materials.get(run.material?)
    }
}

/// The look of `subdivide(mesh, plan)`'s fragments, or `None` when the mesh's source had
/// no texture coordinates, normals or materials.
pub fn subdivide_look(mesh: &Mesh, plan: &SubdivisionPlan) -> Option<Look> {
    let s = &mesh.surface;
    if s.is_empty() {
        return None;
    }
    let corners = plan.fragment_count() * 3;
    let mut uv = s.uv.as_ref().map(|_| Vec::with_capacity(corners));
    let mut normal = s.normal.as_ref().map(|_| Vec::with_capacity(corners));
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let p = tri.map(|i| mesh.positions[i as usize]);
        let tri_uv = s.uv.as_ref().and_then(|v| v.get(t));
        let tri_n = s.normal.as_ref().and_then(|v| v.get(t));
        let n = plan.level(t);
        fragment_lattice(n, |lattice| {
            let w = lattice.map(|(a, b)| lattice_weights(n, a, b));
            if let (Some(out), Some(t_uv)) = (uv.as_mut(), tri_uv) {
                out.extend(w.map(|w| interpolate(t_uv, w).to_array()));
            }
            if let (Some(out), Some(t_n)) = (normal.as_mut(), tri_n) {
                let q = w.map(|w| interpolate(&p, w));
                let face = (q[1] - q[0]).cross(q[2] - q[0]).normalize_or(Vec3::Y);
                out.extend(w.map(|w| interpolate(t_n, w).normalize_or(face).to_array()));
            }
        });
    }
    let runs = s
        .material
        .as_ref()
        .map(|m| material_runs(m, plan, s.materials.len()))
        .unwrap_or_default();
    Some(Look {
        uv,
        normal,
        materials: s.materials.clone(),
        runs,
    })
}

/// Runs of equal material over the fragments ([`SubdivisionPlan::fragments_of`]) of
/// triangles with `per_triangle(t)` material; an index past `materials` (never made by
/// the loaders) reads as none.
fn material_runs(
    per_triangle: &[u32],
    plan: &SubdivisionPlan,
    materials: usize,
) -> Vec<MaterialRun> {
    let mut runs: Vec<MaterialRun> = Vec::new();
    for (t, &m) in per_triangle.iter().enumerate() {
        let material = (m != NO_MATERIAL && (m as usize) < materials).then_some(m as usize);
        let fragments = plan.fragments_of(t);
        match runs.last_mut() {
            Some(last) if last.material == material => last.fragments.end = fragments.end,
            _ => runs.push(MaterialRun {
                fragments,
                material,
            }),
        }
    }
    runs
}
