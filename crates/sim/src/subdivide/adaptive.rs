//! Adaptive subdivision (docs/model.md §7): one level `n_T` per mesh triangle, from its
//! area and the strongest bomb's peak attenuation at its centroid, under a fragment
//! budget. All in `f64` and in triangle order, so the same mesh and bombs give the same
//! levels on every run and machine thread count.

use glam::{DVec3, Vec3};

use super::plan::SubdivisionPlan;
use crate::bomb::Bomb;
use crate::mesh::Mesh;

/// Halvings of `[0, λ_hi]` in the search for `λ*` (docs/model.md §7).
pub const HALVINGS: u32 = 100;

/// The keys of an adaptive scene (`[mesh] subdivision = "adaptive"`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveParams {
    /// `N`: the most fragments (`max_fragments`).
    pub max_fragments: u64,
    /// `n_max`: the highest level of one triangle (`max_subdivision`).
    pub max_subdivision: u32,
    /// `γ`: how strongly bomb strength weighs against area (`adaptive_exponent`).
    pub exponent: f64,
}

/// What planning found.
#[derive(Clone, Debug, PartialEq)]
pub struct AdaptivePlan {
    /// The level of every triangle.
    pub plan: SubdivisionPlan,
    /// The mesh alone has more triangles than `max_fragments`: every `n_T = 1`.
    pub over_budget: bool,
}

impl AdaptivePlan {
    /// The warning of an over-budget plan, for the load report.
    pub fn warning(&self, params: &AdaptiveParams) -> Option<String> {
        self.over_budget.then(|| {
            format!(
                "the mesh has {} triangles, more than mesh.max_fragments = {}: every triangle is one fragment",
                self.plan.triangles(),
                params.max_fragments
            )
        })
    }
}

/// The corners of triangle `t`, widened to `f64`.
fn corners(mesh: &Mesh, t: [u32; 3]) -> [DVec3; 3] {
    t.map(|i| mesh.positions[i as usize].as_dvec3())
}

/// `A_T = |(B − A) × (C − A)| / 2` of every triangle.
pub fn areas(mesh: &Mesh) -> Vec<f64> {
    mesh.triangles
        .iter()
        .map(|&t| {
            let [a, b, c] = corners(mesh, t);
            0.5 * (b - a).cross(c - a).length()
        })
        .collect()
}

/// `s_T = max_k 1 / (a_k d_k² + b_k d_k + c_k)` at every centroid, `1` with no bombs.
pub fn strengths(mesh: &Mesh, bombs: &[Bomb]) -> Vec<f64> {
    mesh.triangles
        .iter()
        .map(|&t| {
            let [a, b, c] = corners(mesh, t);
            let centroid = ((a + b) + c) / 3.0;
            strength_at(centroid, bombs)
        })
        .collect()
}

/// `s` at one point; a bomb at the point gives `1/c`.
fn strength_at(p: DVec3, bombs: &[Bomb]) -> f64 {
    if bombs.is_empty() {
        return 1.0;
    }
    bombs.iter().fold(0.0, |s, k| {
        let d = (p - Vec3::from_array(k.origin).as_dvec3()).length();
        let denom = (k.a as f64 * d * d + k.b as f64 * d) + k.c as f64;
        s.max(1.0 / denom)
    })
}

/// `w_T = A_T · (s_T / max_T s_T)^γ`.
pub fn weights(mesh: &Mesh, bombs: &[Bomb], exponent: f64) -> Vec<f64> {
    let s = strengths(mesh, bombs);
    let top = s.iter().copied().fold(0.0, f64::max);
    areas(mesh)
        .into_iter()
        .zip(s)
        .map(|(area, s)| area * (s / top).powf(exponent))
        .collect()
}

/// `n_T(λ) = clamp(ceil(sqrt(λ·w_T)), 1, n_max)`.
pub fn level(lambda: f64, w: f64, n_max: u32) -> u32 {
    let n = (lambda * w).sqrt().ceil();
    // `n` is at least 0 and NaN-free here; the clamp runs in f64 so no cast overflows.
    n.clamp(1.0, n_max as f64) as u32
}

/// `Σ_T n_T(λ)²`, an exact integer sum.
fn count(lambda: f64, weights: &[f64], n_max: u32) -> u64 {
    weights
        .iter()
        .map(|&w| {
            let n = level(lambda, w, n_max) as u64;
            n * n
        })
        .sum()
}

/// `λ*`: the largest `λ` in `[0, λ_hi]` with `Σ n_T(λ)² ≤ N`, by [`HALVINGS`] halvings
/// (the caller has checked that `λ = 0`, one fragment per triangle, fits).
/// `λ_hi = n_max² / min w_T` puts every triangle of positive weight at `n_max`, so
/// `λ_hi` itself is taken when even that fits.
pub fn lambda_star(weights: &[f64], params: &AdaptiveParams) -> f64 {
    let n_max = params.max_subdivision;
    let w_min = weights
        .iter()
        .copied()
        .filter(|&w| w > 0.0)
        .fold(f64::INFINITY, f64::min);
    if !w_min.is_finite() {
        return 0.0;
    }
    let mut hi = (n_max as f64 * n_max as f64) / w_min;
    if !hi.is_finite() {
        hi = f64::MAX;
    }
    if count(hi, weights, n_max) <= params.max_fragments {
        return hi;
    }
    let mut lo = 0.0;
    for _ in 0..HALVINGS {
        let mid = 0.5 * lo + 0.5 * hi;
        if count(mid, weights, n_max) <= params.max_fragments {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// The adaptive plan of `mesh` (already normalised as the scene asks) for the scene's
/// `bombs` (docs/model.md §7). A mesh with more triangles than `N` gets `n_T = 1`.
pub fn plan_adaptive(mesh: &Mesh, bombs: &[Bomb], params: &AdaptiveParams) -> AdaptivePlan {
    let triangles = mesh.triangles.len();
    if triangles as u64 > params.max_fragments {
        return AdaptivePlan {
            plan: SubdivisionPlan::per_triangle(vec![1; triangles]),
            over_budget: true,
        };
    }
    let w = weights(mesh, bombs, params.exponent);
    let lambda = lambda_star(&w, params);
    let levels = w
        .iter()
        .map(|&w| level(lambda, w, params.max_subdivision))
        .collect();
    AdaptivePlan {
        plan: SubdivisionPlan::per_triangle(levels),
        over_budget: false,
    }
}
