//! Fragments in a blocked structure-of-arrays layout (SPEC §1–2).
//!
//! Fragments are stored in blocks of [`LANES`] ("AoSoA"): each block holds, for each
//! scalar component, `LANES` consecutive values. The hot loops then work on whole
//! `[f32; LANES]` rows, which the compiler turns into SIMD without any per-lane branches,
//! and rayon splits the work by block, so every fragment is computed by the same code in
//! the same order whatever the thread count (bitwise determinism).
//!
//! Memory: 9 floats of rest vertices + 6 floats of state + 1 bit of "hit" flag
//! = 60.125 bytes per fragment (the limit is 64).
//!
//! The last block is padded with zero-area fragments at the origin. Padding lanes are
//! marked as already hit by the ball so they never collide; their motion is computed
//! but never reported.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

/// Fragments per block. 8 × f32 fills one AVX register and two NEON/SSE registers.
pub const LANES: usize = 8;

/// Bytes of simulation state per fragment, used for the memory limit of SPEC §6.
pub const BYTES_PER_FRAGMENT: f64 = (15 * 4) as f64 + 1.0 / 8.0;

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
}

impl Fragments {
    /// Builds fragments from rest triangles; state starts at zero (SPEC §2).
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
        }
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

    /// Current vertices `q_ij = r_ij + x_i` of fragment `i`.
    pub fn vertices(&self, i: usize) -> [Vec3; 3] {
        let x = self.displacement(i);
        self.rest_vertices(i).map(|r| r + x)
    }

    /// Rest centroid `m_i`.
    pub fn rest_centroid(&self, i: usize) -> Vec3 {
        let [a, b, c] = self.rest_vertices(i);
        (a + b + c) / 3.0
    }

    /// Unit normal `n_i` from the winding (paper mode: fragments only translate, so the
    /// rest normal is the current one).
    pub fn normal(&self, i: usize) -> Vec3 {
        let [a, b, c] = self.rest_vertices(i);
        (b - a).cross(c - a).normalize_or_zero()
    }

    /// Resets displacement, velocity and hit flags to the start of a simulation.
    pub fn reset_state(&mut self) {
        self.state.fill(StateBlock::default());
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
