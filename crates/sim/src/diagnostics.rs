//! f64 readings of a simulation's state for tests, reports and examples: a fragment's
//! world inverse inertia, unit orientation and angular velocity, and the kinetic energy
//! of all fragments (docs/model.md §5.3).

use glam::{DMat3, DQuat, DVec3};

use crate::fragments::Fragments;
use crate::lanes::LANES;

/// `J⁻¹` of fragment `i` in f64, from its stored f32 entries (rotation or mass ∝ area).
pub fn inverse_inertia_of(f: &Fragments, i: usize) -> DMat3 {
    let j = &f.body[i / LANES].jinv;
    let e = |k: usize| f64::from(j[k][i % LANES]);
    DMat3::from_cols(
        DVec3::new(e(0), e(3), e(4)),
        DVec3::new(e(3), e(1), e(5)),
        DVec3::new(e(4), e(5), e(2)),
    )
}

/// The stored orientation of fragment `i`, normalised in f64.
pub fn orientation_f64(f: &Fragments, i: usize) -> DQuat {
    DQuat::from_array(f.orientation(i).to_array().map(f64::from)).normalize()
}

/// `ω = R J⁻¹ Rᵀ ℓ` of fragment `i` (with rotation), in f64 from the stored f32 values:
/// what energy checks and the spin cap's tests measure.
pub fn angular_velocity_f64(f: &Fragments, i: usize) -> DVec3 {
    let rot = DMat3::from_quat(orientation_f64(f, i));
    let l = f.angular_momentum(i).as_dvec3();
    rot * (inverse_inertia_of(f, i) * (rot.transpose() * l))
}

/// The kinetic energy `Σ A_i (½|u_i|² + ½ ℓ_i·ω_i)` of the fragments, in f64, weighing
/// each by its rest area (as `mass = "area"` does) with `ω = R J⁻¹ Rᵀ ℓ` (`ℓ` is per
/// unit mass; 0 without rotation). docs/model.md §5.5's "comes to rest" is measured with it.
pub fn kinetic_energy(f: &Fragments) -> f64 {
    (0..f.len())
        .map(|i| {
            let [a, b, c] = f.rest_vertices(i).map(|v| v.as_dvec3());
            let mass = 0.5 * (b - a).cross(c - a).length();
            let u = f.velocity(i).as_dvec3();
            let spin = if f.spin.is_empty() || f.body.is_empty() {
                0.0
            } else {
                f.angular_momentum(i)
                    .as_dvec3()
                    .dot(angular_velocity_f64(f, i))
            };
            mass * 0.5 * (u.length_squared() + spin)
        })
        .sum()
}
