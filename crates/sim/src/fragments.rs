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

use glam::{Quat, Vec3};

pub use crate::blocks::{
    BYTES_PER_FRAGMENT, BodyBlock, LaneRows, RestBlock, SpinBlock, StateBlock, bytes_per_fragment,
};
use crate::inertia::body_blocks;
pub use crate::lanes::LANES;
use crate::physics::Physics;
use crate::pose::{current_normal, current_vertices, rest_normal};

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
        rest_normal(&self.rest_vertices(i))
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
pub(crate) fn fresh_hit_flags(len: usize) -> Vec<u8> {
    let blocks = len.div_ceil(LANES);
    let mut hit = vec![0u8; blocks];
    if let Some(last) = hit.last_mut() {
        let used = len - (blocks - 1) * LANES;
        *last = !((1u16 << used) - 1) as u8;
    }
    hit
}
