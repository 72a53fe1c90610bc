//! Where a fragment is (docs/model.md §2, §5.1): the rotation of its orientation, its
//! body offsets turned into the world ([`Pose`]) and its current vertices and centroid
//! ([`Placed`]), generic over [`Real`] so the scalar references and the SIMD bodies
//! compute the same IEEE operations in the same order. CPU twin of
//! `shaders/shared/pose.wesl`.

use glam::Vec3;

use crate::forces::vertex_mean;
use crate::lanes::{LaneVec3, Real};

/// A 3-vector over [`Real`]: glam's `Vec3` for `f32`, three lane rows for SIMD.
pub type V3<R> = LaneVec3<R>;

/// The per-fragment constants the rigid derivative reads: rest centroid `m`, body
/// offsets `ρ_j`, mass scale `s` and `J⁻¹` (`xx, yy, zz, xy, xz, yz`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Body<R> {
    /// `m = ((r0 + r1) + r2)·(1/3)`.
    pub m: V3<R>,
    /// `ρ_j = r_j − m`.
    pub rho: [V3<R>; 3],
    /// `s_i`.
    pub s: R,
    /// `J_i⁻¹`.
    pub jinv: [R; 6],
}

impl<R: Real> Body<R> {
    /// The constants of a fragment with rest vertices `r`.
    #[inline(always)]
    pub fn new(r: &[V3<R>; 3], s: R, jinv: [R; 6]) -> Self {
        let m = vertex_mean(*r);
        Self {
            m,
            rho: [r[0] - m, r[1] - m, r[2] - m],
            s,
            jinv,
        }
    }
}

/// `q̂ = q·(1/|q|)` with `|q|² = ((x² + y²) + z²) + w²`; also the renormalisation
/// after each step.
#[inline(always)]
pub fn unit<R: Real>(q: [R; 4]) -> [R; 4] {
    let [x, y, z, w] = q;
    let inv = R::splat(1.0) / (x * x + y * y + z * z + w * w).sqrt();
    [x * inv, y * inv, z * inv, w * inv]
}

/// `R(q̂)`, rows first, for a unit quaternion `(x, y, z, w)`.
#[inline(always)]
pub fn rotation<R: Real>(q: [R; 4]) -> [V3<R>; 3] {
    let [x, y, z, w] = q;
    let (one, two) = (R::splat(1.0), R::splat(2.0));
    [
        LaneVec3([
            one - two * (y * y + z * z),
            two * (x * y - z * w),
            two * (x * z + y * w),
        ]),
        LaneVec3([
            two * (x * y + z * w),
            one - two * (x * x + z * z),
            two * (y * z - x * w),
        ]),
        LaneVec3([
            two * (x * z - y * w),
            two * (y * z + x * w),
            one - two * (x * x + y * y),
        ]),
    ]
}

/// `M·v`, each component `(M_a0·v0 + M_a1·v1) + M_a2·v2`.
#[inline(always)]
pub fn mat_vec<R: Real>(m: &[V3<R>; 3], v: V3<R>) -> V3<R> {
    LaneVec3([m[0].dot(v), m[1].dot(v), m[2].dot(v)])
}

/// `Mᵀ·v`, each component `(M_0a·v0 + M_1a·v1) + M_2a·v2`.
#[inline(always)]
pub fn mat_t_vec<R: Real>(m: &[V3<R>; 3], v: V3<R>) -> V3<R> {
    let [a, b, c] = v.0;
    (m[0].scale(a) + m[1].scale(b)) + m[2].scale(c)
}

/// `W·v = R·(J⁻¹·(Rᵀ·v))`, the world inverse inertia applied to `v` (`ω = W·ℓ`).
#[inline(always)]
pub fn world_inverse_inertia<R: Real>(rot: &[V3<R>; 3], jinv: &[R; 6], v: V3<R>) -> V3<R> {
    let [b0, b1, b2] = mat_t_vec(rot, v).0;
    let [xx, yy, zz, xy, xz, yz] = *jinv;
    let jb = LaneVec3([
        xx * b0 + xy * b1 + xz * b2,
        xy * b0 + yy * b1 + yz * b2,
        xz * b0 + yz * b1 + zz * b2,
    ]);
    mat_vec(rot, jb)
}

/// Where a rigid fragment is: `q̂`, `R(q̂)`, the centroid `c = m + x` and the body
/// offsets in the world `d_j = R ρ_j` (vertices `p_j = c + d_j`).
#[derive(Clone, Copy, Debug)]
pub struct Pose<R> {
    /// `q̂`.
    pub qhat: [R; 4],
    /// `R(q̂)`.
    pub rot: [V3<R>; 3],
    /// `c`.
    pub c: V3<R>,
    /// `d_j`.
    pub d: [V3<R>; 3],
}

impl<R: Real> Pose<R> {
    /// The pose of a fragment with constants `body`, displacement `x`, orientation `q`.
    #[inline(always)]
    pub fn new(body: &Body<R>, x: V3<R>, q: [R; 4]) -> Self {
        let qhat = unit(q);
        let rot = rotation(qhat);
        let d = [
            mat_vec(&rot, body.rho[0]),
            mat_vec(&rot, body.rho[1]),
            mat_vec(&rot, body.rho[2]),
        ];
        Self {
            qhat,
            rot,
            c: body.m + x,
            d,
        }
    }

    /// The current vertices `p_j = c + d_j`.
    #[inline(always)]
    pub fn vertices(&self) -> [V3<R>; 3] {
        [self.c + self.d[0], self.c + self.d[1], self.c + self.d[2]]
    }
}

/// glam's vector as a [`V3<f32>`].
pub fn v3(v: Vec3) -> V3<f32> {
    LaneVec3(v.to_array())
}

/// A [`V3<f32>`] as glam's vector.
pub fn vec3(v: V3<f32>) -> Vec3 {
    Vec3::from_array(v.0)
}

/// A fragment placed where it is now (docs/model.md §2, §5.1): its current vertices
/// and centroid, and with an orientation `R(q̂)`. What every contact reads.
#[derive(Clone, Copy, Debug)]
pub struct Placed<R> {
    /// `p_j`.
    pub vertices: [V3<R>; 3],
    /// `c = m + x`.
    pub centroid: V3<R>,
    /// `R(q̂)` with an orientation, else `None`.
    pub rot: Option<[V3<R>; 3]>,
}

impl<R: Real> Placed<R> {
    /// The fragment with rest vertices `rest` and displacement `x`: vertices `r_j + x`
    /// without an orientation (exactly docs/model.md §2), `c + R(q̂)ρ_j` ([`Pose`]) with
    /// orientation `q`.
    #[inline(always)]
    pub fn new(rest: &[V3<R>; 3], x: V3<R>, q: Option<[R; 4]>) -> Self {
        match q {
            None => Self {
                vertices: [rest[0] + x, rest[1] + x, rest[2] + x],
                centroid: centroid(rest, x),
                rot: None,
            },
            Some(q) => {
                let body = Body::new(rest, R::splat(1.0), [R::splat(0.0); 6]);
                let pose = Pose::new(&body, x, q);
                Self {
                    vertices: pose.vertices(),
                    centroid: pose.c,
                    rot: Some(pose.rot),
                }
            }
        }
    }
}

/// The current centroid `c = m + x` of a fragment with rest vertices `rest` and
/// displacement `x`, `m = ((r_0 + r_1) + r_2)·(1/3)`: what [`Placed`] and [`Pose`] hold,
/// with or without an orientation (a rotation about the centroid does not move it).
#[inline(always)]
pub fn centroid<R: Real>(rest: &[V3<R>; 3], x: V3<R>) -> V3<R> {
    vertex_mean(*rest) + x
}

/// The current vertices of a fragment with rest vertices `rest` and displacement `x`:
/// `r_j + x` without rotation (exactly docs/model.md §2), `c + R(q̂)ρ_j` with orientation `q`.
pub fn current_vertices(rest: &[Vec3; 3], x: Vec3, q: Option<[f32; 4]>) -> [Vec3; 3] {
    Placed::new(&rest.map(v3), v3(x), q).vertices.map(vec3)
}

/// The current unit normal: the rest normal `normalize((r1 − r0) × (r2 − r0))`, turned
/// by `R(q̂)` and normalised again with orientation `q` (docs/model.md §4 on rotated fragments).
pub fn current_normal(rest: &[Vec3; 3], q: Option<[f32; 4]>) -> Vec3 {
    let n = rest_normal(rest);
    match q {
        None => n,
        Some(q) => vec3(mat_vec(&rotation(unit(q)), v3(n))).normalize_or_zero(),
    }
}

/// The unit rest normal `normalize((r1 − r0) × (r2 − r0))` from the winding (zero for a
/// degenerate triangle).
pub fn rest_normal(rest: &[Vec3; 3]) -> Vec3 {
    (rest[1] - rest[0])
        .cross(rest[2] - rest[0])
        .normalize_or_zero()
}
