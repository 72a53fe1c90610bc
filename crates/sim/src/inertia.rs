//! The per-fragment constants of the rigid extensions (docs/model.md §5.2–5.3): the mass
//! scale `s_i` and the regularised inverse inertia `J_i⁻¹`, computed once on the host
//! in f64 and shared by both engines ([`body_blocks`]).

use crate::blocks::{BodyBlock, RestBlock};
use crate::lanes::LANES;
use crate::physics::{Mass, Physics};

/// The largest mass scale `s_i = min(Ā / A_i, 100)` (docs/model.md §5.2): slivers are not shot
/// off faster than a hundred times the mean fragment.
pub const MAX_MASS_SCALE: f64 = 100.0;

/// The inertia of a fragment is regularised to `J + 1e-4·tr(J)·𝟙` before it is
/// inverted (docs/model.md §5.3), so slivers get a finite `J⁻¹`.
pub const INERTIA_REGULARISATION: f64 = 1e-4;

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
