//! docs/model.md §5.5's contact resolution for any surface: the frictionless bounce and the
//! sticking contact (and the resting rule) against a tilted normal, a point moving away
//! untouched, and the
//! response turning with the scene (a rotated contact is the rotated response).
#![allow(clippy::unwrap_used, missing_docs)]

use exploder_sim::contact::{ContactLaw, Resolved, resolve_contact};
use exploder_sim::inertia::inverse_inertia;
use exploder_sim::pose::{Placed, v3, vec3};
use glam::{Quat, Vec3};

fn law(restitution: f32, friction: f32) -> ContactLaw {
    ContactLaw {
        restitution,
        friction,
        bounce_speed: 0.1,
        touch: 1e-3,
        spin_cap: f32::INFINITY,
    }
}

/// A small triangle lying in the plane through the origin with normal `n`, not rotating.
fn lying_in(n: Vec3) -> Placed<f32> {
    let a = n.cross(Vec3::X).normalize() * 0.1;
    let b = n.cross(a).normalize() * 0.1;
    Placed::new(&[a, b, -a - b].map(v3), v3(Vec3::ZERO), None)
}

fn tilted() -> Vec3 {
    Vec3::new(0.3, 0.8, -0.5).normalize()
}

#[test]
fn a_frictionless_bounce_reflects_the_normal_velocity_times_e() {
    let n = tilted();
    let (mut x, mut l) = (Vec3::new(1.0, 2.0, 3.0), Vec3::ZERO);
    let u0 = Vec3::new(0.7, -2.0, 0.4);
    let mut u = u0;
    let r = Vec3::new(0.1, -0.2, 0.05);
    let placed = lying_in(n);
    let done = resolve_contact(
        &placed,
        None,
        r,
        n,
        0.25,
        &law(0.5, 0.0),
        &mut x,
        &mut u,
        &mut l,
    );
    assert!((x - (Vec3::new(1.0, 2.0, 3.0) + n * 0.25)).length() < 1e-6);
    let expected = u0 - n * (1.5 * u0.dot(n));
    assert!((u - expected).length() < 1e-5, "{u} vs {expected}");
    // It bounced, so no resting rule applies.
    assert_eq!(done, Resolved::default());
}

#[test]
fn enough_friction_holds_a_sliding_flat_fragment_and_it_comes_to_rest() {
    let n = tilted();
    let (mut x, mut l) = (Vec3::ZERO, Vec3::ZERO);
    // Slow into the surface (no bounce), sliding along it.
    let tangent = n.cross(Vec3::X).normalize();
    let mut u = n * -0.05 + tangent * 0.02;
    let placed = lying_in(n);
    let done = resolve_contact(
        &placed,
        None,
        Vec3::ZERO,
        n,
        0.0,
        &law(0.9, 2.0),
        &mut x,
        &mut u,
        &mut l,
    );
    // Held, flat along `n` and slow: the resting rule stops it.
    assert_eq!(u, Vec3::ZERO);
    assert!(done.rested);
}

#[test]
fn a_point_moving_away_is_only_pushed_out() {
    let n = tilted();
    let (mut x, mut l) = (Vec3::ZERO, Vec3::new(0.0, 1.0, 0.0));
    let mut u = n * 0.5;
    let placed = lying_in(n);
    let done = resolve_contact(
        &placed,
        None,
        Vec3::X,
        n,
        0.1,
        &law(0.5, 0.5),
        &mut x,
        &mut u,
        &mut l,
    );
    assert_eq!(done, Resolved::default());
    assert_eq!(u, n * 0.5);
    assert_eq!(l, Vec3::new(0.0, 1.0, 0.0));
    assert_eq!(x, n * 0.1);
}

/// One spinning fragment touching the ground, and the whole scene turned by `turn`: the
/// turned contact's `x`, `u` and `ℓ` are the first's, turned.
#[test]
fn a_turned_contact_gives_the_turned_response() {
    let rest = [
        Vec3::new(-0.2, 0.0, 0.1),
        Vec3::new(0.3, 0.05, 0.0),
        Vec3::new(0.0, -0.1, 0.4),
    ];
    let rest64 = rest.map(|v| v.as_dvec3().to_array());
    let jinv = inverse_inertia(&rest64).map(|v| v as f32);
    let m = (rest[0] + rest[1] + rest[2]) * (1.0 / 3.0);
    let q = Quat::from_axis_angle(Vec3::new(1.0, 2.0, 0.5).normalize(), 0.7);
    let turn = Quat::from_axis_angle(Vec3::new(-0.4, 0.3, 0.9).normalize(), 1.1);
    let x0 = Vec3::new(0.1, 0.2, -0.3);
    let (u0, l0) = (Vec3::new(0.3, -1.5, 0.2), Vec3::new(0.4, -0.2, 0.9));
    let mut outcome = Vec::new();
    for (frame, n) in [(Quat::IDENTITY, Vec3::Y), (turn, turn * Vec3::Y)] {
        // Turning the scene about the origin: c' = turn·c, q' = turn·q, so p' = turn·p.
        let x = frame * (m + x0) - m;
        let placed = Placed::new(&rest.map(v3), v3(x), Some((frame * q).to_array()));
        let r = vec3(placed.vertices[0]) - vec3(placed.centroid);
        let (mut x, mut u, mut l) = (x, frame * u0, frame * l0);
        let done = resolve_contact(
            &placed,
            Some(&jinv),
            r,
            n,
            0.01,
            &law(0.4, 0.3),
            &mut x,
            &mut u,
            &mut l,
        );
        let back = frame.inverse();
        outcome.push((back * (x + m) - m, back * u, back * l, done));
    }
    let ((x0, u0, l0, d0), (x1, u1, l1, d1)) = (outcome[0], outcome[1]);
    assert_eq!(d0, d1);
    assert!(u0 != Vec3::new(0.3, -1.5, 0.2), "the impulse acted");
    for (a, b) in [(x0, x1), (u0, u1), (l0, l1)] {
        assert!((a - b).length() < 2e-5 * (1.0 + a.length()), "{a} vs {b}");
    }
}
