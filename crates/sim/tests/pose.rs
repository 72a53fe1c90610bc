//! The placed fragment (docs/model.md §2, §5.1): exactly `r_j + x` without an orientation,
//! `c + R(q̂)·ρ_j` with one, and the same bits as `Fragments::vertices`.
#![allow(clippy::unwrap_used, missing_docs)]

use exploder_sim::fragments::Fragments;
use exploder_sim::physics::Physics;
use exploder_sim::pose::{Placed, rest_normal, v3, vec3};
use glam::{Mat3, Quat, Vec3};

fn rest() -> [Vec3; 3] {
    [
        Vec3::new(0.3, -0.1, 0.2),
        Vec3::new(1.1, 0.4, -0.2),
        Vec3::new(-0.2, 0.7, 0.5),
    ]
}

#[test]
fn without_an_orientation_the_vertices_are_rest_plus_x_exactly() {
    let x = Vec3::new(0.125, -2.5, 3.0);
    let placed = Placed::new(&rest().map(v3), v3(x), None);
    assert_eq!(placed.vertices.map(vec3), rest().map(|r| r + x));
    let m = (rest()[0] + rest()[1] + rest()[2]) * (1.0 / 3.0);
    assert_eq!(vec3(placed.centroid), m + x);
    assert!(placed.rot.is_none());
}

#[test]
fn with_an_orientation_the_body_turns_about_its_centroid() {
    let x = Vec3::new(0.5, 0.25, -1.0);
    let q = Quat::from_axis_angle(Vec3::new(0.2, 1.0, -0.4).normalize(), 1.3);
    // Stored unnormalised: the placement uses q̂.
    let placed = Placed::new(&rest().map(v3), v3(x), Some((q * 2.0).to_array()));
    let m = (rest()[0] + rest()[1] + rest()[2]) * (1.0 / 3.0);
    let c = vec3(placed.centroid);
    assert_eq!(c, m + x);
    let rot = placed.rot.unwrap();
    let want = Mat3::from_quat(q);
    for (j, r) in rest().into_iter().enumerate() {
        let p = vec3(placed.vertices[j]);
        assert!((p - (c + q * (r - m))).length() < 1e-6, "vertex {j}");
        assert!((vec3(rot[j]) - want.row(j)).length() < 1e-6, "row {j}");
    }
}

#[test]
fn fragments_place_their_vertices_with_the_same_bits() {
    let mut frags = Fragments::from_triangles(&[rest(), rest().map(|r| r * 2.0)]);
    frags.set_physics(&Physics {
        rotation: true,
        ..Physics::default()
    });
    let q = Quat::from_axis_angle(Vec3::X, 0.4);
    let x = Vec3::new(0.1, 0.2, 0.3);
    frags.set_state(1, x, Vec3::ZERO);
    frags.set_spin(1, q, Vec3::ZERO);
    let placed = Placed::new(&frags.rest_vertices(1).map(v3), v3(x), Some(q.to_array()));
    assert_eq!(frags.vertices(1), placed.vertices.map(vec3));
    assert_eq!(frags.rest_normal(0), rest_normal(&rest()));
    assert!((rest_normal(&rest()).length() - 1.0).abs() < 1e-6);
}
