//! The bounding volume hierarchy of a collider's triangles (docs/model.md §8): built once
//! on the host, deterministically, by the surface area heuristic, and flattened into one
//! array of plain-data nodes that the CPU walks and the GPU uploads as it is. The walk
//! ([`Bvh::first_entry`]) is the CPU twin of `collider_walk` in
//! `shaders/shared/collider.wesl`.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

use crate::geometry::{Shear, segment_enters_triangle};

/// The deepest BVH a collider may have: the GPU walk keeps a stack of this many nodes.
pub const MAX_DEPTH: u32 = 48;

/// Triangles in a leaf at most.
pub const MAX_LEAF: usize = 4;

/// `count` of an inner node: this bit, and the split axis in the low bits.
pub const INNER: u32 = 1 << 31;

/// Slack of the slab test, in units of the segment parameter `σ ∈ [0, 1]`: larger than
/// its rounding, so a box is never missed where a triangle in it is entered.
pub const SLAB_SLACK: f32 = 1e-6;

/// One node, in depth-first order. Inner (`count & INNER`): the left child is the next
/// node, the right child is `first`, the split axis is `count & 3`. Leaf: triangles
/// `first..first + count` of [`Bvh::triangles`].
///
/// Keep in sync with `BvhNode` in `shaders/shared/collider.wesl` (32 bytes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
#[repr(C)]
pub struct BvhNode {
    /// Lower corner of the box.
    pub lo: [f32; 3],
    /// Right child (inner) or first triangle (leaf).
    pub first: u32,
    /// Upper corner of the box.
    pub hi: [f32; 3],
    /// `INNER | axis`, or the leaf's triangle count.
    pub count: u32,
}

impl BvhNode {
    /// Whether this is an inner node.
    pub fn is_inner(&self) -> bool {
        self.count & INNER != 0
    }
}

/// A collider triangle in BVH order, with its index in the collider mesh (the tie rule
/// of docs/model.md §8 orders by it).
///
/// Keep in sync with `BvhTriangle` in `shaders/shared/collider.wesl` (48 bytes).
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
#[repr(C)]
pub struct BvhTriangle {
    /// Vertex 0.
    pub a: [f32; 3],
    /// Index of the triangle in the collider mesh.
    pub index: u32,
    /// Vertex 1.
    pub b: [f32; 3],
    /// Padding (0).
    pub pad0: u32,
    /// Vertex 2.
    pub c: [f32; 3],
    /// Padding (0).
    pub pad1: u32,
}

impl BvhTriangle {
    /// The three vertices.
    pub fn vertices(&self) -> [Vec3; 3] {
        [self.a, self.b, self.c].map(Vec3::from_array)
    }
}

/// How inner nodes are split.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Split {
    /// The surface area heuristic over every position along each axis (sorted sweep).
    Sweep,
    /// The surface area heuristic over this many equal bins of the centroids' extent.
    Binned(u32),
}

/// The split the scenes use: binned SAH, chosen by measurement (docs/performance-collider.md).
pub const DEFAULT_SPLIT: Split = Split::Binned(16);

/// Why a BVH could not be built.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum BvhError {
    /// The tree would be deeper than the GPU walk's stack.
    #[error("its BVH is {depth} levels deep, more than the {max} the GPU walk can follow")]
    TooDeep {
        /// Depth reached (at least).
        depth: u32,
        /// The bound.
        max: u32,
    },
    /// No triangles.
    #[error("it has no triangles")]
    Empty,
}

/// A flattened BVH.
#[derive(Clone, Debug, PartialEq)]
pub struct Bvh {
    /// Nodes, root first.
    pub nodes: Vec<BvhNode>,
    /// Triangles in leaf order.
    pub triangles: Vec<BvhTriangle>,
    /// Levels from the root to the deepest leaf (a lone leaf: 1).
    pub depth: u32,
}

/// The first entry of a segment into a collider.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Entry {
    /// The triangle's index in the collider mesh.
    pub triangle: u32,
    /// `σ ∈ [0, 1]` along the segment.
    pub sigma: f32,
}

#[derive(Clone, Copy)]
struct Aabb {
    lo: Vec3,
    hi: Vec3,
}

impl Aabb {
    const EMPTY: Aabb = Aabb {
        lo: Vec3::INFINITY,
        hi: Vec3::NEG_INFINITY,
    };

    fn grow(self, p: Vec3) -> Aabb {
        Aabb {
            lo: self.lo.min(p),
            hi: self.hi.max(p),
        }
    }

    fn union(self, o: Aabb) -> Aabb {
        Aabb {
            lo: self.lo.min(o.lo),
            hi: self.hi.max(o.hi),
        }
    }

    /// Half the surface area (the SAH needs only ratios); 0 when empty.
    fn half_area(self) -> f64 {
        let e = (self.hi - self.lo).max(Vec3::ZERO).as_dvec3();
        e.x * e.y + e.y * e.z + e.z * e.x
    }
}

struct Builder<'a> {
    tris: &'a [[Vec3; 3]],
    boxes: Vec<Aabb>,
    centroids: Vec<Vec3>,
    split: Split,
    max_depth: u32,
    nodes: Vec<BvhNode>,
    order: Vec<u32>,
    depth: u32,
}

impl Bvh {
    /// The BVH of `tris` by `split`, refused when deeper than `max_depth`.
    pub fn build(tris: &[[Vec3; 3]], split: Split, max_depth: u32) -> Result<Bvh, BvhError> {
        if tris.is_empty() {
            return Err(BvhError::Empty);
        }
        let boxes: Vec<Aabb> = tris
            .iter()
            .map(|t| Aabb::EMPTY.grow(t[0]).grow(t[1]).grow(t[2]))
            .collect();
        let centroids = boxes.iter().map(|b| (b.lo + b.hi) * 0.5).collect();
        let mut b = Builder {
            tris,
            boxes,
            centroids,
            split,
            max_depth,
            nodes: Vec::with_capacity(2 * tris.len() / MAX_LEAF + 1),
            order: Vec::with_capacity(tris.len()),
            depth: 0,
        };
        let mut items: Vec<u32> = (0..tris.len() as u32).collect();
        b.node(&mut items, 1)?;
        let triangles = b
            .order
            .iter()
            .map(|&i| {
                let [a, bb, c] = b.tris[i as usize];
                BvhTriangle {
                    a: a.to_array(),
                    index: i,
                    b: bb.to_array(),
                    pad0: 0,
                    c: c.to_array(),
                    pad1: 0,
                }
            })
            .collect();
        Ok(Bvh {
            nodes: b.nodes,
            triangles,
            depth: b.depth,
        })
    }

    /// The first front-face entry of segment `o + σ·d` (shear `sh` of `d`), and the
    /// number of nodes whose box was tested. Children are visited near side first (by
    /// the sign of `d` along the split axis); a box farther than the best entry so far
    /// is skipped.
    pub fn first_entry(&self, o: Vec3, sh: &Shear) -> (Option<Entry>, u32) {
        let mut stack = [0u32; MAX_DEPTH as usize];
        let mut sp = 0usize;
        let mut node = 0u32;
        let mut best: Option<Entry> = None;
        let mut bound = 1.0f32;
        let mut visited = 0u32;
        loop {
            visited += 1;
            let n = &self.nodes[node as usize];
            if slab_hits(n, o, sh, bound) {
                if n.is_inner() {
                    let axis = (n.count & 3) as usize;
                    let (near, far) = if sh.inv[axis] < 0.0 {
                        (n.first, node + 1)
                    } else {
                        (node + 1, n.first)
                    };
                    stack[sp] = far;
                    sp += 1;
                    node = near;
                    continue;
                }
                for t in &self.triangles[n.first as usize..(n.first + n.count) as usize] {
                    if let Some(s) = segment_enters_triangle(o, sh, &t.vertices())
                        && best
                            .is_none_or(|b| s < b.sigma || (s == b.sigma && t.index < b.triangle))
                    {
                        best = Some(Entry {
                            triangle: t.index,
                            sigma: s,
                        });
                        bound = s;
                    }
                }
            }
            if sp == 0 {
                return (best, visited);
            }
            sp -= 1;
            node = stack[sp];
        }
    }
}

/// The same entry as [`Bvh::first_entry`] by testing every triangle of `tris` in order:
/// the oracle the walk is tested against.
pub fn first_entry_brute_force(tris: &[[Vec3; 3]], o: Vec3, sh: &Shear) -> Option<Entry> {
    let mut best: Option<Entry> = None;
    for (i, t) in tris.iter().enumerate() {
        if let Some(s) = segment_enters_triangle(o, sh, t)
            && best.is_none_or(|b| s < b.sigma)
        {
            best = Some(Entry {
                triangle: i as u32,
                sigma: s,
            });
        }
    }
    best
}

/// Whether segment `o + σ·d`, `σ ∈ [0, bound]`, meets node `n`'s box (with
/// [`SLAB_SLACK`]). An axis where `d` is 0 has no slab: `o` must lie within the box there.
fn slab_hits(n: &BvhNode, o: Vec3, sh: &Shear, bound: f32) -> bool {
    let mut near = 0.0f32;
    let mut far = bound;
    for k in 0..3 {
        let inv = sh.inv[k];
        if inv.is_infinite() {
            if o[k] < n.lo[k] || o[k] > n.hi[k] {
                return false;
            }
            continue;
        }
        let t0 = (n.lo[k] - o[k]) * inv;
        let t1 = (n.hi[k] - o[k]) * inv;
        near = near.max(t0.min(t1));
        far = far.min(t0.max(t1));
    }
    near <= far + SLAB_SLACK
}

impl Builder<'_> {
    /// Appends the subtree of `items` at `depth`; returns its node index.
    fn node(&mut self, items: &mut [u32], depth: u32) -> Result<u32, BvhError> {
        if depth > self.max_depth {
            return Err(BvhError::TooDeep {
                depth,
                max: self.max_depth,
            });
        }
        self.depth = self.depth.max(depth);
        let bounds = items
            .iter()
            .fold(Aabb::EMPTY, |a, &i| a.union(self.boxes[i as usize]));
        let at = self.nodes.len() as u32;
        self.nodes.push(BvhNode {
            lo: bounds.lo.to_array(),
            first: 0,
            hi: bounds.hi.to_array(),
            count: 0,
        });
        let split = if items.len() <= 1 {
            None
        } else {
            self.choose(items, bounds)
        };
        let Some((axis, left)) = split else {
            self.nodes[at as usize].first = self.order.len() as u32;
            self.nodes[at as usize].count = items.len() as u32;
            self.order.extend_from_slice(items);
            return Ok(at);
        };
        let (l, r) = items.split_at_mut(left);
        self.node(l, depth + 1)?;
        let right = self.node(r, depth + 1)?;
        self.nodes[at as usize].first = right;
        self.nodes[at as usize].count = INNER | axis as u32;
        Ok(at)
    }

    /// The split of `items`: its axis and how many go left, with `items` reordered so
    /// the left ones come first; `None` for a leaf. A leaf is made when it holds at most
    /// [`MAX_LEAF`] triangles and the SAH finds no cheaper split.
    fn choose(&self, items: &mut [u32], bounds: Aabb) -> Option<(usize, usize)> {
        let best = match self.split {
            Split::Sweep => self.sweep(items),
            Split::Binned(bins) => self.binned(items, bins.max(2) as usize),
        };
        let leaf_cost = items.len() as f64;
        let area = bounds.half_area();
        let (axis, cost, _) = match best {
            Some(b) if area > 0.0 => b,
            // Every centroid in one point (or a flat, zero-area box): split the list in
            // half so a big pile still becomes a tree.
            _ if items.len() > MAX_LEAF => {
                return Some((0, items.len() / 2));
            }
            _ => return None,
        };
        // SAH cost of the split relative to the box: one traversal plus the expected
        // triangle tests.
        let split_cost = 1.0 + cost / area;
        if items.len() <= MAX_LEAF && split_cost >= leaf_cost {
            return None;
        }
        let left = self.partition(items, axis, best.expect("checked").2);
        Some((axis, left))
    }

    /// Orders `items` along `axis` by `key` and returns how many fall left of `at`.
    fn partition(&self, items: &mut [u32], axis: usize, at: SplitAt) -> usize {
        let c = &self.centroids;
        match at {
            SplitAt::Rank(k) => {
                sort_along(items, c, axis);
                k
            }
            SplitAt::Plane { lo, scale, bin } => {
                let bin_of = |i: u32| bin_index(c[i as usize][axis], lo, scale);
                items.sort_by_key(|&i| (bin_of(i) > bin, i));
                items.iter().filter(|&&i| bin_of(i) <= bin).count()
            }
        }
    }

    /// The cheapest sorted-sweep split: (axis, `A_L·N_L + A_R·N_R`, where).
    fn sweep(&self, items: &[u32]) -> Option<(usize, f64, SplitAt)> {
        let n = items.len();
        let mut best: Option<(usize, f64, SplitAt)> = None;
        let mut sorted = items.to_vec();
        let mut right_area = vec![0.0f64; n];
        for axis in 0..3 {
            sort_along(&mut sorted, &self.centroids, axis);
            let mut acc = Aabb::EMPTY;
            for k in (1..n).rev() {
                acc = acc.union(self.boxes[sorted[k] as usize]);
                right_area[k] = acc.half_area();
            }
            let mut left = Aabb::EMPTY;
            for k in 1..n {
                left = left.union(self.boxes[sorted[k - 1] as usize]);
                let cost = left.half_area() * k as f64 + right_area[k] * (n - k) as f64;
                if best.as_ref().is_none_or(|b| cost < b.1) {
                    best = Some((axis, cost, SplitAt::Rank(k)));
                }
            }
        }
        best
    }

    /// The cheapest split between `bins` equal bins of the centroids' extent.
    fn binned(&self, items: &[u32], bins: usize) -> Option<(usize, f64, SplitAt)> {
        let cb = items
            .iter()
            .fold(Aabb::EMPTY, |a, &i| a.grow(self.centroids[i as usize]));
        let mut best: Option<(usize, f64, SplitAt)> = None;
        let mut counts = vec![0usize; bins];
        let mut boxes = vec![Aabb::EMPTY; bins];
        let mut right_area = vec![0.0f64; bins];
        let mut right_count = vec![0usize; bins];
        for axis in 0..3 {
            let (lo, hi) = (cb.lo[axis], cb.hi[axis]);
            if hi <= lo {
                continue;
            }
            let scale = bins as f32 / (hi - lo);
            counts.fill(0);
            boxes.fill(Aabb::EMPTY);
            for &i in items {
                let b = bin_index(self.centroids[i as usize][axis], lo, scale).min(bins - 1);
                counts[b] += 1;
                boxes[b] = boxes[b].union(self.boxes[i as usize]);
            }
            let (mut acc, mut cnt) = (Aabb::EMPTY, 0);
            for b in (1..bins).rev() {
                acc = acc.union(boxes[b]);
                cnt += counts[b];
                right_area[b] = acc.half_area();
                right_count[b] = cnt;
            }
            let (mut left, mut lc) = (Aabb::EMPTY, 0);
            for b in 1..bins {
                left = left.union(boxes[b - 1]);
                lc += counts[b - 1];
                if lc == 0 || right_count[b] == 0 {
                    continue;
                }
                let cost = left.half_area() * lc as f64 + right_area[b] * right_count[b] as f64;
                if best.as_ref().is_none_or(|x| cost < x.1) {
                    let at = SplitAt::Plane {
                        lo,
                        scale,
                        bin: b - 1,
                    };
                    best = Some((axis, cost, at));
                }
            }
        }
        best
    }
}

/// Where a chosen split falls.
#[derive(Clone, Copy)]
enum SplitAt {
    /// The first `k` along the axis (sweep).
    Rank(usize),
    /// Bins `0..=bin` go left.
    Plane { lo: f32, scale: f32, bin: usize },
}

fn bin_index(c: f32, lo: f32, scale: f32) -> usize {
    ((c - lo) * scale).max(0.0) as usize
}

/// Sorts `items` by centroid along `axis`, ties by index (deterministic).
fn sort_along(items: &mut [u32], centroids: &[Vec3], axis: usize) {
    items.sort_by(|&a, &b| {
        centroids[a as usize][axis]
            .total_cmp(&centroids[b as usize][axis])
            .then(a.cmp(&b))
    });
}
