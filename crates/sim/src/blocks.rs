//! The blocked structure-of-arrays layout of the fragments (docs/model.md §1–2): each
//! block holds, for each scalar component, [`LANES`] consecutive values ("AoSoA"), so
//! the hot loops work on whole `[f32; LANES]` rows without per-lane branches.
//!
//! Every block is uploaded to the GPU as is: keep each in sync with its layout in
//! `shaders/shared/fragments.wesl` (the GPU crate's layout tests check the sizes).

use bytemuck::{Pod, Zeroable};

use crate::lanes::LANES;
use crate::physics::Physics;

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
