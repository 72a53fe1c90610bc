//! The order in which a culled step packs fragments into blocks (issue 12).
//!
//! A culled block sums every bomb that pushes one of its eight lanes, so lanes far
//! apart make each other sum bombs that only push the other. Fragment order follows
//! the mesh's faces, which need not be near each other, so unless fragment order
//! already packs compact blocks, a culled step runs on a copy of the fragments sorted
//! by the Morton (Z-order) code of their rest centroids and writes the state back. A
//! lane's result does not depend on the lanes beside it (a bomb left out adds `+0.0`),
//! so the bits are those of fragment order; spawning and everything outside the step
//! keep fragment order (docs/model.md §3).

use glam::Vec3;
use rayon::prelude::*;

use crate::fragments::{Fragments, LANES, LaneRows};
use crate::physics::Physics;

/// Bits per axis of the Morton code: 2³⁰ cells, far finer than any mesh we step.
const MORTON_BITS: u32 = 10;

/// Blocks per rayon task of the copies (large enough to amortise scheduling).
const BLOCKS_PER_TASK: usize = 256;

/// Host bytes per fragment of the copy and its two maps, held by a simulation once
/// one of its steps is culled (if Morton order wins).
pub fn bytes_per_fragment(physics: &Physics) -> f64 {
    crate::fragments::bytes_per_fragment(physics) + 8.0
}

/// Whether a scene with `bombs` given bombs and maybe a ball can have culled steps
/// (so holds the copy): a ball spawns bombs, and given ones may overlap in time.
pub fn may_cull(bombs: usize, ball: bool) -> bool {
    ball || bombs >= crate::reach_grid::CULL_MIN_BOMBS
}

/// The order culled steps run a simulation's fragments in: fragment order where its
/// blocks are already compact, else a copy in Morton order of the rest centroids.
#[derive(Clone, Debug)]
pub struct SpatialOrder {
    /// `(fragments, spin blocks, body blocks)` of the fragments it was made for.
    shape: (usize, usize, usize),
    sorted: Option<Sorted>,
}

/// A copy of the fragments in Morton order with the maps between the two orders. The
/// padding lanes of the last block are slots too, after every fragment, so they compute
/// what they compute in fragment order. Rest geometry and per-fragment constants are
/// copied once; state is copied in and out around each step.
#[derive(Clone, Debug)]
struct Sorted {
    /// `ids[slot]`: the lane (fragment or padding) in `slot` of the copy.
    ids: Vec<u32>,
    /// `slots[id]`: where lane `id` sits in the copy.
    slots: Vec<u32>,
    copy: Fragments,
}

impl SpatialOrder {
    /// The order for `frags` ([`block_order`]; fragment order wins where each face's
    /// fragments fill whole blocks), with the copy it needs.
    pub fn new(frags: &Fragments) -> Self {
        let shape = (frags.len(), frags.spin.len(), frags.body.len());
        let sorted = block_order(frags).map(|ids| Sorted::new(frags, ids));
        Self { shape, sorted }
    }

    /// Whether this order was made for fragments shaped like `frags`: the same count and
    /// the same number of spin and body blocks. Only the shape is compared: rest geometry
    /// never changes in a simulation, and `Simulation::set_physics`, which changes the
    /// per-fragment constants, drops the order.
    pub fn fits(&self, frags: &Fragments) -> bool {
        self.shape == (frags.len(), frags.spin.len(), frags.body.len())
    }

    /// The fragments in the order the step packs them (padding left out); `None` for
    /// fragment order.
    pub fn ids(&self) -> Option<&[u32]> {
        self.sorted.as_ref().map(|s| &s.ids[..s.copy.len()])
    }

    /// Runs `step` on the fragments in this order: on `frags` itself, or on the copy
    /// with the state of `frags`, written back after.
    pub fn run(&mut self, frags: &mut Fragments, step: impl FnOnce(&mut Fragments)) {
        let Some(s) = &mut self.sorted else {
            return step(frags);
        };
        permute(&mut s.copy.state, &frags.state, &s.ids);
        permute(&mut s.copy.spin, &frags.spin, &s.ids);
        step(&mut s.copy);
        permute(&mut frags.state, &s.copy.state, &s.slots);
        permute(&mut frags.spin, &s.copy.spin, &s.slots);
    }
}

impl Sorted {
    /// The copy of `frags` in the order `ids` (fragments only; padding goes last).
    fn new(frags: &Fragments, mut ids: Vec<u32>) -> Self {
        let lanes = frags.rest.len() * LANES;
        ids.extend(frags.len() as u32..lanes as u32);
        let mut slots = vec![0u32; lanes];
        for (slot, &id) in ids.iter().enumerate() {
            slots[id as usize] = slot as u32;
        }
        let mut copy = frags.clone();
        for (slot, &id) in ids.iter().enumerate() {
            let ((b, l), (sb, sl)) = (lane(slot), lane(id as usize));
            copy.rest[b].copy_lane(l, &frags.rest[sb], sl);
            if let Some(body) = copy.body.get_mut(b) {
                body.copy_lane(l, &frags.body[sb], sl);
            }
        }
        Self { ids, slots, copy }
    }
}

/// The fragments in Morton order of their rest centroids if that packs blocks whose
/// boxes are smaller on average than fragment order's, else `None` (fragment order).
/// The CPU engine's culled steps run in it.
pub fn block_order(frags: &Fragments) -> Option<Vec<u32>> {
    let ids = morton_order(frags);
    let in_order: Vec<u32> = (0..frags.len() as u32).collect();
    (block_spread(frags, &ids) < block_spread(frags, &in_order)).then_some(ids)
}

/// The mean, over the blocks that `ids` packs, of the summed side lengths of the box
/// of their rest vertices: what a block's bomb query grows with.
fn block_spread(frags: &Fragments, ids: &[u32]) -> f64 {
    let total: f64 = ids
        .chunks(LANES)
        .map(|block| {
            let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
            for v in block.iter().flat_map(|&i| frags.rest_vertices(i as usize)) {
                (lo, hi) = (lo.min(v), hi.max(v));
            }
            f64::from((hi - lo).element_sum())
        })
        .sum();
    total / ids.len().div_ceil(LANES).max(1) as f64
}

/// `(block, lane)` of lane index `i`.
fn lane(i: usize) -> (usize, usize) {
    (i / LANES, i % LANES)
}

/// Sets lane `i` of `to` to lane `from_lane[i]` of `from`, in parallel by block.
fn permute<B: LaneRows + Send + Sync>(to: &mut [B], from: &[B], from_lane: &[u32]) {
    to.par_chunks_mut(BLOCKS_PER_TASK)
        .enumerate()
        .for_each(|(t, run)| {
            for (i, block) in run.iter_mut().enumerate() {
                let b = t * BLOCKS_PER_TASK + i;
                for l in 0..LANES {
                    let (sb, sl) = lane(from_lane[b * LANES + l] as usize);
                    block.copy_lane(l, &from[sb], sl);
                }
            }
        });
}

/// The fragments sorted by the Morton code of their rest centroids on a grid of
/// `2^MORTON_BITS` cells per axis over the centroids' bounding cube; ties keep
/// fragment order, so the order is a pure function of the rest geometry.
fn morton_order(frags: &Fragments) -> Vec<u32> {
    let centroids: Vec<Vec3> = (0..frags.len()).map(|i| frags.rest_centroid(i)).collect();
    let (lo, hi) = centroids.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), c| (lo.min(*c), hi.max(*c)),
    );
    let top = ((1u32 << MORTON_BITS) - 1) as f32;
    let scale = top / (hi - lo).max_element().max(f32::MIN_POSITIVE);
    let mut keyed: Vec<(u32, u32)> = centroids
        .iter()
        .enumerate()
        .map(|(i, c)| {
            // `as u32` saturates, so a centroid on the far face lands in the last cell.
            let cell = ((*c - lo) * scale).to_array().map(|v| v.min(top) as u32);
            (morton(cell), i as u32)
        })
        .collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, i)| i).collect()
}

/// Interleaves the low [`MORTON_BITS`] bits of `x, y, z` as `…z1y1x1z0y0x0`.
fn morton(cell: [u32; 3]) -> u32 {
    let spread = |v: u32| (0..MORTON_BITS).fold(0u32, |k, bit| k | (((v >> bit) & 1) << (3 * bit)));
    spread(cell[0]) | (spread(cell[1]) << 1) | (spread(cell[2]) << 2)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri(x: f32, y: f32) -> [Vec3; 3] {
        let o = Vec3::new(x, y, 0.0);
        [o, o + Vec3::X * 0.1, o + Vec3::Y * 0.1]
    }

    #[test]
    fn morton_interleaves_bits_x_first() {
        assert_eq!(morton([1, 0, 0]), 0b001);
        assert_eq!(morton([0, 1, 0]), 0b010);
        assert_eq!(morton([0, 0, 1]), 0b100);
        assert_eq!(morton([3, 0, 1]), 0b001_101);
        assert_eq!(morton([1023, 1023, 1023]), (1 << 30) - 1);
    }

    #[test]
    fn order_groups_neighbours_and_is_a_permutation() {
        // Faces alternate between two far clusters; the order puts each cluster together.
        let tris: Vec<[Vec3; 3]> = (0..20)
            .map(|i| tri(if i % 2 == 0 { 0.0 } else { 10.0 }, i as f32 * 0.01))
            .collect();
        let order = morton_order(&Fragments::from_triangles(&tris));
        let (left, right) = order.split_at(10);
        assert!(left.iter().all(|i| i % 2 == 0), "{order:?}");
        assert!(right.iter().all(|i| i % 2 == 1), "{order:?}");
        let mut sorted = order.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..20).collect::<Vec<u32>>());
    }

    #[test]
    fn fragments_already_in_order_keep_it() {
        let tris: Vec<[Vec3; 3]> = (0..20).map(|i| tri(i as f32, 0.0)).collect();
        let order = SpatialOrder::new(&Fragments::from_triangles(&tris));
        assert_eq!(order.ids(), None);
    }

    #[test]
    fn a_step_on_the_copy_writes_each_fragment_back_in_place() {
        let tris: Vec<[Vec3; 3]> = (0..13).map(|i| tri((i * 7 % 13) as f32, 0.0)).collect();
        let mut frags = Fragments::from_triangles(&tris);
        let mut order = SpatialOrder::new(&frags);
        assert!(order.fits(&frags));
        assert!(
            order.ids().is_some(),
            "faces out of order take the Morton order"
        );
        for i in 0..frags.len() {
            frags.set_state(i, Vec3::splat(i as f32), Vec3::ZERO);
        }
        // The step moves each slot's fragment by its rest centroid's x.
        order.run(&mut frags, |copy| {
            for slot in 0..copy.len() {
                let x = copy.displacement(slot) + Vec3::X * copy.rest_centroid(slot).x;
                copy.set_state(slot, x, Vec3::ONE);
            }
        });
        for i in 0..frags.len() {
            let want = Vec3::splat(i as f32) + Vec3::X * frags.rest_centroid(i).x;
            assert_eq!(frags.displacement(i), want, "fragment {i}");
            assert_eq!(frags.velocity(i), Vec3::ONE);
        }
    }
}
