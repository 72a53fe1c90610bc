//! The rigid-fragment extensions of docs/model.md §5: which are on ([`Physics`]) and the
//! per-fragment constants they need, computed once on the host and shared by both
//! engines ([`body_blocks`]).
//!
//! With every extension off ([`Physics::is_paper`]) the simulation is the paper's,
//! bit for bit: no extra memory, the §2–4 code paths unchanged.

use glam::{DMat3, DQuat, DVec3};

use crate::fragments::{BodyBlock, Fragments, LANES, RestBlock};

/// The largest mass scale `s_i = min(Ā / A_i, 100)` (docs/model.md §5.2): slivers are not shot
/// off faster than a hundred times the mean fragment.
pub const MAX_MASS_SCALE: f64 = 100.0;

/// The inertia of a fragment is regularised to `J + 1e-4·tr(J)·𝟙` before it is
/// inverted (docs/model.md §5.3), so slivers get a finite `J⁻¹`.
pub const INERTIA_REGULARISATION: f64 = 1e-4;

/// How bombs scale with fragment size (docs/model.md §5.2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Mass {
    /// Every fragment gets the same acceleration (paper mode, `s_i = 1`).
    #[default]
    Uniform,
    /// Mass ∝ area: the acceleration from bombs is scaled by `s_i = min(Ā / A_i, 100)`.
    Area,
}

/// The ground plane `y = height` (docs/model.md §5.5), normal `(0, 1, 0)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ground {
    /// `y_g`.
    pub height: f32,
    /// `e ∈ [0, 1]`.
    pub restitution: f32,
    /// `μ ≥ 0`.
    pub friction: f32,
}

/// The default `max_angular_speed` in rad/s (docs/model.md §5.6), Unity's and PhysX's default.
pub const DEFAULT_MAX_ANGULAR_SPEED: f32 = 50.0;

/// The §5 extensions of one simulation. [`Physics::default`] is paper mode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Physics {
    /// Rotation from torque (§5.3): the state gains `q` and `ℓ`.
    pub rotation: bool,
    /// Mass model (§5.2).
    pub mass: Mass,
    /// Gravity `g` in scene units/s² (§5.4).
    pub gravity: [f32; 3],
    /// Linear drag `k_d` in 1/s (§5.4).
    pub drag: f32,
    /// Angular drag `k_a` in 1/s (§5.4).
    pub angular_drag: f32,
    /// The ground plane, when there is one (§5.5).
    pub ground: Option<Ground>,
    /// `ω_max` in rad/s (§5.6), `inf` allowed; it acts only with rotation on.
    pub max_angular_speed: f32,
}

impl Default for Physics {
    fn default() -> Self {
        Self {
            rotation: false,
            mass: Mass::Uniform,
            gravity: [0.0; 3],
            drag: 0.0,
            angular_drag: 0.0,
            ground: None,
            max_angular_speed: DEFAULT_MAX_ANGULAR_SPEED,
        }
    }
}

impl Physics {
    /// True when every extension is off: the paper's model, computed by the paper-mode
    /// code paths bit for bit as before §5 existed. The cap (§5.6) acts only on
    /// rotation, so it does not count.
    pub fn is_paper(&self) -> bool {
        let uncapped = Physics {
            max_angular_speed: DEFAULT_MAX_ANGULAR_SPEED,
            ..*self
        };
        uncapped == Physics::default()
    }

    /// `ω_cap = min(ω_max, (π/4)/h)` for steps of size `h` (docs/model.md §5.6): no fragment
    /// turns more than π/4 in a step. Computed once in f32 and given to both engines.
    pub fn spin_cap(&self, h: f32) -> f32 {
        (std::f32::consts::FRAC_PI_4 / h).min(self.max_angular_speed)
    }

    /// Whether fragments carry per-fragment constants ([`BodyBlock`]): with rotation
    /// (`J⁻¹`) or with mass ∝ area (`s_i`).
    pub fn needs_body(&self) -> bool {
        self.rotation || self.mass == Mass::Area
    }

    /// `|g|`, used by the ground contact's micro-bounce rule.
    pub fn gravity_magnitude(&self) -> f32 {
        let [x, y, z] = self.gravity;
        (x * x + y * y + z * z).sqrt()
    }
}

/// The per-fragment constants of `len` fragments with rest blocks `rest`: `s_i` and
/// the regularised `J_i⁻¹` (docs/model.md §5.2–5.3), computed in f64 and stored as f32.
/// Padding lanes get `s = 0` and `J⁻¹ = 0`, so they never move.
pub fn body_blocks(rest: &[RestBlock], len: usize, physics: &Physics) -> Vec<BodyBlock> {
    let tri = |i: usize| -> [[f64; 3]; 3] {
        let r = &rest[i / LANES].r;
        let l = i % LANES;
        [0, 1, 2].map(|j| [0, 1, 2].map(|c| f64::from(r[3 * j + c][l])))
    };
    let areas: Vec<f64> = (0..len).map(|i| area(&tri(i))).collect();
    let mean_area = if len == 0 {
        0.0
    } else {
        areas.iter().sum::<f64>() / len as f64
    };
    let mut body = vec![BodyBlock::default(); rest.len()];
    for (i, &area) in areas.iter().enumerate() {
        let (b, l) = (i / LANES, i % LANES);
        let s = match physics.mass {
            Mass::Uniform => 1.0,
            Mass::Area if area > 0.0 => (mean_area / area).min(MAX_MASS_SCALE),
            Mass::Area => MAX_MASS_SCALE,
        };
        body[b].s[l] = s as f32;
        let jinv = inverse_inertia(&tri(i));
        for (row, v) in body[b].jinv.iter_mut().zip(jinv) {
            row[l] = v as f32;
        }
    }
    body
}

/// Area of a triangle.
fn area([a, b, c]: &[[f64; 3]; 3]) -> f64 {
    let e1 = sub(*b, *a);
    let e2 = sub(*c, *a);
    let n = [
        e1[1] * e2[2] - e1[2] * e2[1],
        e1[2] * e2[0] - e1[0] * e2[2],
        e1[0] * e2[1] - e1[1] * e2[0],
    ];
    0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt()
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `(J + 1e-4·tr(J)·𝟙)⁻¹` with `J = (1/3) Σ_j (|ρ_j|² 𝟙 − ρ_j ρ_jᵀ)`, as the six
/// entries `xx, yy, zz, xy, xz, yz` of the symmetric inverse ([`BodyBlock::jinv`]).
/// A fragment whose vertices coincide gets 0.
pub fn inverse_inertia(v: &[[f64; 3]; 3]) -> [f64; 6] {
    let m = [0, 1, 2].map(|c| (v[0][c] + v[1][c] + v[2][c]) / 3.0);
    let mut j = [[0.0f64; 3]; 3];
    for p in v {
        let rho = sub(*p, m);
        let r2 = rho[0] * rho[0] + rho[1] * rho[1] + rho[2] * rho[2];
        for (a, row) in j.iter_mut().enumerate() {
            for (b, e) in row.iter_mut().enumerate() {
                let delta = if a == b { r2 } else { 0.0 };
                *e += (delta - rho[a] * rho[b]) / 3.0;
            }
        }
    }
    let tr = j[0][0] + j[1][1] + j[2][2];
    if tr.is_nan() || tr <= 0.0 {
        return [0.0; 6];
    }
    for (a, row) in j.iter_mut().enumerate() {
        row[a] += INERTIA_REGULARISATION * tr;
    }
    let inv = invert3(&j);
    [
        inv[0][0], inv[1][1], inv[2][2], inv[0][1], inv[0][2], inv[1][2],
    ]
}

/// Inverse of a symmetric positive definite 3×3 matrix by cofactors.
fn invert3(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let c =
        |r0: usize, c0: usize, r1: usize, c1: usize| m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
    let cof = [
        [c(1, 1, 2, 2), -c(1, 0, 2, 2), c(1, 0, 2, 1)],
        [-c(0, 1, 2, 2), c(0, 0, 2, 2), -c(0, 0, 2, 1)],
        [c(0, 1, 1, 2), -c(0, 0, 1, 2), c(0, 0, 1, 1)],
    ];
    let det = m[0][0] * cof[0][0] + m[0][1] * cof[0][1] + m[0][2] * cof[0][2];
    // inverse = adjugate / det = cofactorᵀ / det.
    let mut inv = [[0.0; 3]; 3];
    for (a, row) in inv.iter_mut().enumerate() {
        for (b, e) in row.iter_mut().enumerate() {
            *e = cof[b][a] / det;
        }
    }
    inv
}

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

#[cfg(test)]
#[allow(
    clippy::needless_range_loop,
    reason = "matrix indices read like the math"
)]
mod tests {
    use super::*;

    #[test]
    fn inverse_inertia_inverts_the_regularised_inertia() {
        let v = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 2.0, 0.5]];
        let [xx, yy, zz, xy, xz, yz] = inverse_inertia(&v);
        let inv = [[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]];
        // Rebuild J + 1e-4 tr(J) 1 and check J·J⁻¹ = 1.
        let m = [0, 1, 2].map(|c| (v[0][c] + v[1][c] + v[2][c]) / 3.0);
        let mut j = [[0.0f64; 3]; 3];
        for p in &v {
            let rho = sub(*p, m);
            let r2: f64 = rho.iter().map(|x| x * x).sum();
            for a in 0..3 {
                for b in 0..3 {
                    j[a][b] += (if a == b { r2 } else { 0.0 } - rho[a] * rho[b]) / 3.0;
                }
            }
        }
        let tr = j[0][0] + j[1][1] + j[2][2];
        for a in 0..3 {
            j[a][a] += 1e-4 * tr;
        }
        for a in 0..3 {
            for b in 0..3 {
                let p: f64 = (0..3).map(|k| j[a][k] * inv[k][b]).sum();
                let want = if a == b { 1.0 } else { 0.0 };
                assert!((p - want).abs() < 1e-12, "J·J⁻¹[{a}][{b}] = {p}");
            }
        }
    }

    #[test]
    fn coincident_vertices_get_zero_inverse_inertia() {
        assert_eq!(inverse_inertia(&[[1.0, 2.0, 3.0]; 3]), [0.0; 6]);
    }

    #[test]
    fn default_is_paper_mode() {
        assert!(Physics::default().is_paper());
        let p = Physics {
            drag: 0.1,
            ..Physics::default()
        };
        assert!(!p.is_paper());
        assert!(!p.needs_body());
        let capped = Physics {
            max_angular_speed: 3.0,
            ..Physics::default()
        };
        assert!(capped.is_paper(), "the cap alone changes nothing");
    }

    #[test]
    fn spin_cap_is_the_lower_of_max_and_a_quarter_turn_per_step() {
        let h = 1.0 / 240.0;
        let p = Physics::default();
        assert_eq!(p.spin_cap(h), 50.0);
        let free = Physics {
            max_angular_speed: f32::INFINITY,
            ..p
        };
        assert_eq!(free.spin_cap(h), std::f32::consts::FRAC_PI_4 / h);
        assert!((free.spin_cap(h) - 188.495_56).abs() < 1e-3);
    }
}
