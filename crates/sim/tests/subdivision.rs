//! docs/model.md §1 subdivision properties.
#![allow(clippy::unwrap_used, missing_docs)]

use exploder_sim::Mesh;
use exploder_sim::subdivide::{SubdivisionPlan, subdivide};
use glam::Vec3;

fn area(t: &[Vec3; 3]) -> Vec3 {
    (t[1] - t[0]).cross(t[2] - t[0]) * 0.5
}

#[test]
fn n_squared_fragments_areas_sum_winding_kept() {
    let mesh = Mesh {
        positions: vec![
            Vec3::new(0.1, -0.3, 0.2),
            Vec3::new(1.2, 0.1, -0.4),
            Vec3::new(-0.2, 0.9, 0.5),
            Vec3::new(0.7, 0.8, 1.1),
        ],
        triangles: vec![[0, 1, 2], [1, 3, 2]],
        ..Mesh::default()
    };
    for n in 1..=8u32 {
        let frags = subdivide(&mesh, &uniform(&mesh, n));
        let per = (n * n) as usize;
        assert_eq!(frags.len(), mesh.triangles.len() * per, "n={n}");
        for (ti, t) in mesh.triangles.iter().enumerate() {
            let parent = t.map(|i| mesh.positions[i as usize]);
            let pa = area(&parent);
            let pn = pa.normalize();
            let mut sum = 0.0f64;
            for f in ti * per..(ti + 1) * per {
                let fa = area(&frags.rest_vertices(f));
                assert!(
                    fa.normalize().dot(pn) > 0.9999,
                    "n={n} fragment {f} keeps the winding"
                );
                assert!(
                    (fa.length() - pa.length() / per as f32).abs() < 1e-5,
                    "equal areas"
                );
                sum += fa.length() as f64;
                // Every fragment lies in the parent's plane.
                for v in frags.rest_vertices(f) {
                    assert!((v - parent[0]).dot(pn).abs() < 1e-5);
                }
            }
            assert!(
                (sum - pa.length() as f64).abs() < 1e-5 * pa.length() as f64,
                "n={n}: {sum} vs {}",
                pa.length()
            );
        }
    }
}

#[test]
fn first_level_is_the_triangle_itself() {
    let mesh = Mesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        triangles: vec![[0, 1, 2]],
        ..Mesh::default()
    };
    let f = subdivide(&mesh, &uniform(&mesh, 1));
    // P(0,0) = C, P(1,0) = A, P(0,1) = B: the same triangle, rotated, same winding.
    assert_eq!(f.rest_vertices(0), [Vec3::Y, Vec3::ZERO, Vec3::X]);
    assert_eq!(f.normal(0), Vec3::Z);
}

/// Every triangle of `mesh` at level `n`.
fn uniform(mesh: &Mesh, n: u32) -> SubdivisionPlan {
    SubdivisionPlan::uniform(mesh.triangles.len(), n)
}

#[test]
fn a_uniform_plan_is_n_squared_fragments_per_triangle_in_triangle_order() {
    let plan = SubdivisionPlan::uniform(5, 3);
    assert_eq!(plan.fragment_count(), 45);
    assert_eq!(plan.uniform_level(), Some(3));
    assert_eq!(plan.fragments_of(2), 18..27);
    assert_eq!(plan.triangle_of(26), 2);
    assert_eq!(plan.triangle_of(27), 3);
    // Level 0 means the triangle itself.
    assert_eq!(SubdivisionPlan::uniform(4, 0).fragment_count(), 4);
}

#[test]
fn per_triangle_levels_cut_each_triangle_at_its_own_level() {
    let mesh = Mesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)],
        triangles: vec![[0, 1, 2], [1, 3, 2], [0, 1, 3]],
        ..Mesh::default()
    };
    let plan = SubdivisionPlan::per_triangle(vec![2, 1, 3]);
    assert_eq!(plan.uniform_level(), None);
    assert_eq!(plan.fragment_count(), 4 + 1 + 9);
    assert_eq!(
        (0..3).map(|t| plan.fragments_of(t)).collect::<Vec<_>>(),
        [0..4, 4..5, 5..14]
    );
    let owners: Vec<usize> = (0..14).map(|i| plan.triangle_of(i)).collect();
    assert_eq!(owners, [0, 0, 0, 0, 1, 2, 2, 2, 2, 2, 2, 2, 2, 2]);
    // Each triangle's fragments are that triangle cut alone at its level, in order.
    let frags = subdivide(&mesh, &plan);
    assert_eq!(frags.len(), 14);
    for t in 0..3 {
        let alone = Mesh {
            triangles: vec![mesh.triangles[t]],
            ..mesh.clone()
        };
        let cut = subdivide(&alone, &uniform(&alone, plan.level(t)));
        for (k, f) in plan.fragments_of(t).enumerate() {
            assert_eq!(frags.rest_vertices(f), cut.rest_vertices(k), "triangle {t}");
        }
    }
    // A plan equal to the uniform one cuts the same fragments.
    let same = subdivide(&mesh, &SubdivisionPlan::per_triangle(vec![2, 2, 2]));
    assert_eq!(same, subdivide(&mesh, &uniform(&mesh, 2)));
}
