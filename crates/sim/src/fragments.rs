//! Fragments in a blocked structure-of-arrays layout (docs/model.md §1–2).
//!
//! Fragments are stored in blocks of [`LANES`] ("AoSoA"): each block holds, for each
//! scalar component, `LANES` consecutive values. The hot loops then work on whole
//! `[f32; LANES]` rows, which the compiler turns into SIMD without any per-lane branches,
//! and rayon splits the work by block, so every fragment is computed by the same code in
//! the same order whatever the thread count (bitwise determinism).
//!
//! Memory in paper mode: 9 floats of rest vertices + 6 floats of state + 1 bit of
//! "hit" flag = 60.125 bytes per fragment (the limit is 64). The rigid extensions of
//! docs/model.md §5 add per-fragment constants ([`BodyBlock`], 7 floats, with rotation or mass
//! ∝ area) and the rotational state ([`SpinBlock`], 8 floats, with rotation), only
//! when a scene turns them on ([`bytes_per_fragment`]).
//!
//! The last block is padded with zero-area fragments at the origin. Padding lanes are
//! marked as already hit by the ball so they never collide; their motion is computed
//! but never reported.

use bytemuck::{Pod, Zeroable};
use glam::{Quat, Vec3};

use crate::physics::{Physics, body_blocks};
use crate::rigid_step::{current_normal, current_vertices};

/// Fragments per block. 8 × f32 fills one AVX register and two NEON/SSE registers.
pub const LANES: usize = 8;

/// Bytes of simulation state per fragment in paper mode, used for the memory limit of
/// docs/model.md §6.
pub const BYTES_PER_FRAGMENT: f64 = (15 * 4) as f64 + 1.0 / 8.0;

/// Bytes per fragment with the extensions `physics` turns on (docs/model.md §5): paper mode's
/// [`BYTES_PER_FRAGMENT`], plus a [`BodyBlock`] lane with rotation or mass ∝ area, plus
/// a [`SpinBlock`] lane with rotation.
pub fn bytes_per_fragment(physics: &Physics) -> f64 {
    let lane = |bytes: usize| (bytes / LANES) as f64;
    let mut b = BYTES_PER_FRAGMENT;
    if physics.needs_body() {
        b += lane(std::mem::size_of::<BodyBlock>());
    }
    if physics.rotation {
        b += lane(std::mem::size_of::<SpinBlock>());
    }
    b
}

/// The rest geometry of [`LANES`] fragments: `r[3*j + c][lane]` is component `c`
/// (x, y, z) of rest vertex `j` (0, 1, 2).
///
/// Uploaded to the GPU as is: keep in sync with the rest layout in `shaders/shared/fragments.wesl`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
#[repr(C)]
pub struct RestBlock {
    /// Rest vertex components, 9 rows of `LANES`.
    pub r: [[f32; LANES]; 9],
}

/// The state of [`LANES`] fragments: displacement `x` and velocity `u`, 3 rows each.
///
/// Uploaded to the GPU as is: keep in sync with the state layout in `shaders/shared/fragments.wesl`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
#[repr(C)]
pub struct StateBlock {
    /// Displacement `x_i` by component.
    pub x: [[f32; LANES]; 3],
    /// Velocity `u_i` by component.
    pub u: [[f32; LANES]; 3],
}

/// The rotational state of [`LANES`] fragments (docs/model.md §5.1): the orientation `q` as
/// rows x, y, z (vector part) and w (scalar part), the angular momentum per unit
/// mass `ℓ`, and how often the angular speed cap or the turn limit acted (docs/model.md
/// §5.6).
/// [`SpinBlock::default`] is the identity orientation at rest, never capped.
///
/// Uploaded to the GPU as is: keep in sync with the spin layout in `shaders/shared/fragments.wesl`.
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
#[repr(C)]
pub struct SpinBlock {
    /// Orientation quaternion `q_i` by component: x, y, z, w.
    pub q: [[f32; LANES]; 4],
    /// Angular momentum per unit mass `ℓ_i` by component.
    pub l: [[f32; LANES]; 3],
    /// How many times the cap or the turn limit acted on fragment `i`: steps whose end
    /// they changed, plus ground impulses the cap changed. An f32 so the block stays rows
    /// of f32 on both engines; exact up to 2²⁴ (it stops counting there).
    pub capped: [f32; LANES],
}

impl Default for SpinBlock {
    fn default() -> Self {
        let mut q = [[0.0; LANES]; 4];
        q[3] = [1.0; LANES];
        Self {
            q,
            l: [[0.0; LANES]; 3],
            capped: [0.0; LANES],
        }
    }
}

/// The per-fragment constants of [`LANES`] fragments (docs/model.md §5.2–5.3), computed once on
/// the host ([`crate::physics::body_blocks`]) and shared by both engines: the mass
/// scale `s_i` and the symmetric regularised inverse inertia `J_i⁻¹` per unit mass.
///
/// Uploaded to the GPU as is: keep in sync with the body layout in `shaders/shared/fragments.wesl`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
#[repr(C)]
pub struct BodyBlock {
    /// `s_i = min(Ā / A_i, 100)` (1 with uniform mass; 0 in padding lanes).
    pub s: [f32; LANES],
    /// `J_i⁻¹` entries `xx, yy, zz, xy, xz, yz` (0 in padding lanes).
    pub jinv: [[f32; LANES]; 6],
}

/// A block made of rows of [`LANES`] `f32`, lane `l` of every row belonging to the
/// block's fragment `l`.
pub trait LaneRows: Pod {
    /// Copies fragment `from_lane` of `from` into lane `lane` of `self`.
    #[inline]
    fn copy_lane(&mut self, lane: usize, from: &Self, from_lane: usize) {
        let to: &mut [[f32; LANES]] = bytemuck::cast_slice_mut(std::slice::from_mut(self));
        let from: &[[f32; LANES]] = bytemuck::cast_slice(std::slice::from_ref(from));
        for (t, f) in to.iter_mut().zip(from) {
            t[lane] = f[from_lane];
        }
    }
}

impl LaneRows for RestBlock {}
impl LaneRows for StateBlock {}
impl LaneRows for SpinBlock {}
impl LaneRows for BodyBlock {}

/// All fragments of a subdivided mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Fragments {
    len: usize,
    /// Rest geometry by block; never changes during a simulation.
    pub rest: Vec<RestBlock>,
    /// State by block.
    pub state: Vec<StateBlock>,
    /// Bit `lane` of `hit[block]` is set once the fragment has been hit by the ball.
    pub hit: Vec<u8>,
    /// Orientation and angular momentum by block: one per block with rotation on
    /// (docs/model.md §5.3), empty otherwise.
    pub spin: Vec<SpinBlock>,
    /// Per-fragment constants by block: one per block with rotation or mass ∝ area
    /// on (docs/model.md §5.2–5.3), empty otherwise.
    pub body: Vec<BodyBlock>,
}

impl Fragments {
    /// Builds fragments from rest triangles; state starts at zero (docs/model.md §2).
    pub fn from_triangles(tris: &[[Vec3; 3]]) -> Self {
        let blocks = tris.len().div_ceil(LANES);
        let mut rest = vec![RestBlock::default(); blocks];
        for (i, t) in tris.iter().enumerate() {
            let (b, l) = (i / LANES, i % LANES);
            for (j, v) in t.iter().enumerate() {
                rest[b].r[3 * j][l] = v.x;
                rest[b].r[3 * j + 1][l] = v.y;
                rest[b].r[3 * j + 2][l] = v.z;
            }
        }
        Self {
            len: tris.len(),
            rest,
            state: vec![StateBlock::default(); blocks],
            hit: fresh_hit_flags(tris.len()),
            spin: Vec::new(),
            body: Vec::new(),
        }
    }

    /// Allocates (or drops) the rotational state and the per-fragment constants that
    /// `physics` needs, and resets the state to time 0.
    pub fn set_physics(&mut self, physics: &Physics) {
        self.body = if physics.needs_body() {
            body_blocks(&self.rest, self.len, physics)
        } else {
            Vec::new()
        };
        self.spin = if physics.rotation {
            vec![SpinBlock::default(); self.rest.len()]
        } else {
            Vec::new()
        };
        self.reset_state();
    }

    /// Whether the fragments rotate (docs/model.md §5.3).
    pub fn rotates(&self) -> bool {
        !self.spin.is_empty()
    }

    /// Number of fragments (without padding).
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when there are no fragments.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Rest vertices `r_i0, r_i1, r_i2` of fragment `i`.
    pub fn rest_vertices(&self, i: usize) -> [Vec3; 3] {
        let (b, l) = (i / LANES, i % LANES);
        let r = &self.rest[b].r;
        [0, 1, 2].map(|j| Vec3::new(r[3 * j][l], r[3 * j + 1][l], r[3 * j + 2][l]))
    }

    /// Displacement `x_i`.
    pub fn displacement(&self, i: usize) -> Vec3 {
        let s = &self.state[i / LANES];
        let l = i % LANES;
        Vec3::new(s.x[0][l], s.x[1][l], s.x[2][l])
    }

    /// Velocity `u_i`.
    pub fn velocity(&self, i: usize) -> Vec3 {
        let s = &self.state[i / LANES];
        let l = i % LANES;
        Vec3::new(s.u[0][l], s.u[1][l], s.u[2][l])
    }

    /// Sets the state of fragment `i` (used by tests and by GPU readback).
    pub fn set_state(&mut self, i: usize, x: Vec3, u: Vec3) {
        let s = &mut self.state[i / LANES];
        let l = i % LANES;
        for c in 0..3 {
            s.x[c][l] = x[c];
            s.u[c][l] = u[c];
        }
    }

    /// Whether fragment `i` has been hit by the ball.
    pub fn is_hit(&self, i: usize) -> bool {
        self.hit[i / LANES] & (1 << (i % LANES)) != 0
    }

    /// Orientation `q_i` (identity without rotation), as stored (not normalised).
    pub fn orientation(&self, i: usize) -> Quat {
        match self.spin.get(i / LANES) {
            Some(s) => {
                let l = i % LANES;
                Quat::from_xyzw(s.q[0][l], s.q[1][l], s.q[2][l], s.q[3][l])
            }
            None => Quat::IDENTITY,
        }
    }

    /// Angular momentum per unit mass `ℓ_i` (zero without rotation).
    pub fn angular_momentum(&self, i: usize) -> Vec3 {
        match self.spin.get(i / LANES) {
            Some(s) => {
                let l = i % LANES;
                Vec3::new(s.l[0][l], s.l[1][l], s.l[2][l])
            }
            None => Vec3::ZERO,
        }
    }

    /// How many times the angular speed cap or the turn limit acted on fragment `i`
    /// (docs/model.md §5.6; 0 without rotation).
    pub fn capped_steps(&self, i: usize) -> u64 {
        self.spin
            .get(i / LANES)
            .map_or(0, |s| s.capped[i % LANES] as u64)
    }

    /// The sum of [`Fragments::capped_steps`] over every fragment: how many times the
    /// cap shaped the result (`capped_spin_steps` in the CLI's JSON).
    pub fn capped_spin_steps(&self) -> u64 {
        (0..self.len).map(|i| self.capped_steps(i)).sum()
    }

    /// Sets the rotational state of fragment `i` (tests and GPU readback); ignored
    /// without rotation.
    pub fn set_spin(&mut self, i: usize, q: Quat, l: Vec3) {
        if let Some(s) = self.spin.get_mut(i / LANES) {
            let lane = i % LANES;
            for (c, v) in q.to_array().into_iter().enumerate() {
                s.q[c][lane] = v;
            }
            for c in 0..3 {
                s.l[c][lane] = l[c];
            }
        }
    }

    /// Current centroid `c_i = m_i + x_i`.
    pub fn centroid(&self, i: usize) -> Vec3 {
        self.rest_centroid(i) + self.displacement(i)
    }

    /// The stored orientation as `(x, y, z, w)` with rotation on, else `None`.
    fn spin_q(&self, i: usize) -> Option<[f32; 4]> {
        self.rotates().then(|| self.orientation(i).to_array())
    }

    /// Current vertices of fragment `i`: `q_ij = r_ij + x_i` in paper mode (docs/model.md §2),
    /// `q_ij = c_i + R(q̂_i)·ρ_ij` with rotation (docs/model.md §5.1), computed with the
    /// engine's own formula ([`current_vertices`]), so the ground test sees the same
    /// bits.
    pub fn vertices(&self, i: usize) -> [Vec3; 3] {
        current_vertices(&self.rest_vertices(i), self.displacement(i), self.spin_q(i))
    }

    /// Rest centroid `m_i = ((r_0 + r_1) + r_2)·(1/3)`, as the engines compute it.
    pub fn rest_centroid(&self, i: usize) -> Vec3 {
        let [a, b, c] = self.rest_vertices(i);
        (a + b + c) * (1.0 / 3.0)
    }

    /// Unit rest normal `n_i` from the winding.
    pub fn rest_normal(&self, i: usize) -> Vec3 {
        let [a, b, c] = self.rest_vertices(i);
        (b - a).cross(c - a).normalize_or_zero()
    }

    /// Current unit normal: the rest normal in paper mode (fragments only translate),
    /// rotated by `R(q̂_i)` with rotation.
    pub fn normal(&self, i: usize) -> Vec3 {
        current_normal(&self.rest_vertices(i), self.spin_q(i))
    }

    /// Resets displacement, velocity, orientation, angular momentum and hit flags to
    /// the start of a simulation.
    pub fn reset_state(&mut self) {
        self.state.fill(StateBlock::default());
        self.spin.fill(SpinBlock::default());
        self.hit = fresh_hit_flags(self.len);
    }
}

/// Hit flags with nothing hit, except the padding lanes of the last block, which count
/// as already hit so they never collide.
fn fresh_hit_flags(len: usize) -> Vec<u8> {
    let blocks = len.div_ceil(LANES);
    let mut hit = vec![0u8; blocks];
    if let Some(last) = hit.last_mut() {
        let used = len - (blocks - 1) * LANES;
        *last = !((1u16 << used) - 1) as u8;
    }
    hit
}
