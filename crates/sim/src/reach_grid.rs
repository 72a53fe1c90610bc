//! Which bombs can reach a block of fragments (issue 12): a uniform grid over the reach
//! spheres of the bombs that push during one step, queried per block and stage.
//!
//! A bomb with reach `r` at a stage time pushes no vertex farther than `r` from its
//! centre (docs/model.md §2: `g_k = 0` when `d > reach`). [`ReachGrid::near`] lists, in bomb
//! order, the stage's bombs whose sphere meets the box of a block's 24 vertices; every
//! bomb it leaves out would have added `±0.0` to sums that are never `−0.0` (they start
//! at `+0.0`, and an IEEE sum is `−0.0` only when both terms are), so the result is the
//! same bits as summing every bomb. The box test computes the box's distance with the
//! same `f32` operations, in the same order, as the lane body computes `d`
//! ([`crate::forces::bomb_sums_block`]) from per-axis gaps no larger than any vertex's,
//! so by the monotonicity of IEEE rounding no vertex of the box has a smaller `d`. A
//! box with a non-finite coordinate takes the whole list (a NaN vertex makes every
//! term NaN).

use crate::bomb::{ActiveBomb, Bomb};
use crate::lanes::{LANES, LaneVec3, Lanes};
use crate::stage::{Stage, StageTimes};

/// Below this many bombs at a stage a block sums them all: the query costs more.
pub(crate) const CULL_MIN_BOMBS: usize = 8;

/// A sphere this many cells wide or more is summed by every block, not gridded.
const WIDE_SPHERE_CELLS: f32 = 8.0;

/// A block whose box meets at most this many cells reads them all; a larger one reads
/// only the cells its fragments' own boxes meet.
const FEW_CELLS: usize = 8;

/// Cells per gridded bomb at most (plus a floor), so memory stays linear in bombs.
const CELLS_PER_BOMB: usize = 8;
const CELLS_FLOOR: usize = 4096;

/// The reach spheres of the bombs that push at some stage of one step.
#[derive(Clone, Debug, Default)]
pub struct ReachGrid {
    /// Per stage (start, half, end), the step's bombs in bomb order with that stage's
    /// fade and reach; reach `−inf` where the bomb does not push at that stage.
    stage: [Vec<ActiveBomb>; 3],
    /// Bombs every block sums (infinite or very wide reach), ascending.
    always: Vec<u32>,
    /// Grid corner, `1 / cell size` and cells per axis.
    corner: [f32; 3],
    /// The far corner of the gridded spheres' bounds: a box beyond it, or short of
    /// `corner`, meets none of them (the clamped cell range would say otherwise).
    far: [f32; 3],
    inv_cell: f32,
    dims: [usize; 3],
    /// Compressed cell lists: cell `c` holds `entries[starts[c]..starts[c + 1]]`,
    /// ascending bomb positions.
    starts: Vec<u32>,
    entries: Vec<u32>,
}

/// Per-thread buffers of [`ReachGrid::near`].
#[derive(Clone, Debug, Default)]
pub struct NearScratch {
    cells: Vec<u32>,
    marks: Vec<u64>,
    bombs: Vec<ActiveBomb>,
}

/// The stage index of [`ReachGrid::stage`].
fn stage_slot(stage: Stage) -> usize {
    match stage {
        Stage::Start => 0,
        Stage::Half => 1,
        Stage::End => 2,
    }
}

impl ReachGrid {
    /// Indexes the bombs of `bombs` that push at some stage time of `st`.
    pub fn build(&mut self, bombs: &[Bomb], st: &StageTimes) {
        for s in &mut self.stage {
            s.clear();
        }
        self.always.clear();
        // The step's bombs and their largest reach (spheres grow while active).
        let mut radius = Vec::new();
        for bomb in bombs {
            let times = [st.t0, st.t_half, st.t1];
            let reach = times.map(|t| bomb.pushing_reach(t));
            if reach.iter().all(Option::is_none) {
                continue;
            }
            let mut r_max = 0.0f32;
            for (slot, (t, r)) in times.iter().zip(reach).enumerate() {
                let active = match r {
                    Some(r) => {
                        r_max = r_max.max(r);
                        ActiveBomb {
                            origin: bomb.origin,
                            abc: [bomb.a, bomb.b, bomb.c],
                            fade: 1.0 - (t - bomb.start) / bomb.duration,
                            reach: r,
                        }
                    }
                    None => ActiveBomb {
                        origin: bomb.origin,
                        abc: [bomb.a, bomb.b, bomb.c],
                        fade: 0.0,
                        reach: f32::NEG_INFINITY,
                    },
                };
                self.stage[slot].push(active);
            }
            radius.push(r_max);
        }
        self.grid(&radius);
    }

    /// Lays the grid over the spheres `(stage origin, radius[i])`.
    fn grid(&mut self, radius: &[f32]) {
        let origins: Vec<[f32; 3]> = self.stage[0].iter().map(|b| b.origin).collect();
        let finite: Vec<f32> = radius.iter().copied().filter(|r| r.is_finite()).collect();
        let mean = finite.iter().map(|&r| f64::from(r)).sum::<f64>() / finite.len().max(1) as f64;

        let mut cell = (mean as f32).max(f32::MIN_POSITIVE);
        // Rounding margin: the box test's gaps are within an ulp or two of the truth.
        let grown = |r: f32| r * (1.0 + 1e-4) + 1e-30;
        let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
        for (i, (&o, &r)) in origins.iter().zip(radius).enumerate() {
            if !r.is_finite() || r >= WIDE_SPHERE_CELLS * cell || !o.iter().all(|v| v.is_finite()) {
                self.always.push(i as u32);
                continue;
            }
            for a in 0..3 {
                lo[a] = lo[a].min(o[a] - grown(r));
                hi[a] = hi[a].max(o[a] + grown(r));
            }
        }
        let gridded = origins.len() - self.always.len();
        if gridded == 0 {
            self.dims = [0; 3];
            self.starts.clear();
            self.entries.clear();
            return;
        }
        let budget = (CELLS_PER_BOMB * gridded).max(CELLS_FLOOR) as f64;
        let ext = [0, 1, 2].map(|a| f64::from(hi[a] - lo[a]).max(0.0));
        let cells_of = |c: f32| ext.map(|e| ((e / f64::from(c)).ceil() as usize).max(1));
        let mut dims = cells_of(cell);
        let count = |d: [usize; 3]| (d[0] as f64) * (d[1] as f64) * (d[2] as f64);
        while count(dims) > budget {
            cell *= (count(dims) / budget).cbrt().max(1.01) as f32;
            dims = cells_of(cell);
        }
        self.corner = lo;
        self.far = hi;
        self.inv_cell = 1.0 / cell;
        self.dims = dims;
        self.fill(&origins, radius, grown);
    }

    /// Counting sort of the gridded spheres into their cells, in bomb order.
    fn fill(&mut self, origins: &[[f32; 3]], radius: &[f32], grown: impl Fn(f32) -> f32) {
        let cells = self.dims[0] * self.dims[1] * self.dims[2];
        self.starts.clear();
        self.starts.resize(cells + 1, 0);
        let mut always = self.always.iter().peekable();
        let mut ranges = Vec::with_capacity(origins.len());
        for (i, (&o, &r)) in origins.iter().zip(radius).enumerate() {
            if always.peek() == Some(&&(i as u32)) {
                always.next();
                continue;
            }
            let a = self.cell_range(o.map(|v| v - grown(r)), o.map(|v| v + grown(r)));
            let starts = &mut self.starts;
            for_each_cell(self.dims, a, |c| starts[c + 1] += 1);
            ranges.push((i as u32, a));
        }
        for c in 0..cells {
            self.starts[c + 1] += self.starts[c];
        }
        self.entries.clear();
        self.entries.resize(self.starts[cells] as usize, 0);
        let mut next = self.starts[..cells].to_vec();
        for (i, a) in ranges {
            let (dims, entries) = (self.dims, &mut self.entries);
            for_each_cell(dims, a, |c| {
                entries[next[c] as usize] = i;
                next[c] += 1;
            });
        }
    }

    /// The cells (inclusive ranges per axis) that a box `[lo, hi]` meets, clamped to the
    /// grid. Monotone in each bound, so overlapping boxes give overlapping ranges.
    #[inline]
    fn cell_range(&self, lo: [f32; 3], hi: [f32; 3]) -> [[usize; 2]; 3] {
        let mut r = [[0; 2]; 3];
        for a in 0..3 {
            // Truncation is floor for the clamped, non-negative offsets; `as` saturates
            // (boxes are finite, so no NaN reaches here).
            let at = |v: f32| {
                let c = ((v - self.corner[a]) * self.inv_cell).max(0.0) as usize;
                c.min(self.dims[a] - 1)
            };
            r[a] = [at(lo[a]), at(hi[a])];
        }
        r
    }

    /// The bombs of `stage` whose reach sphere meets the box of one lane's three
    /// vertices `q`, in bomb order; `all` (the stage's whole list) when culling cannot
    /// pay or a box is not finite.
    #[inline(always)]
    pub fn near<'a, L: Lanes>(
        &'a self,
        stage: Stage,
        q: &[LaneVec3<L>; 3],
        all: &'a [ActiveBomb],
        scratch: &'a mut NearScratch,
    ) -> &'a [ActiveBomb] {
        if all.len() < CULL_MIN_BOMBS {
            return all;
        }
        let Some(boxes) = lane_boxes(q) else {
            return all;
        };
        self.near_boxes(stage_slot(stage), &boxes, scratch);
        // Of the bombs whose sphere meets a lane's box, keep those that push one of the
        // lanes' vertices, tested as the lane body tests it: the same bits, fewer terms.
        let bombs = &mut scratch.bombs;
        let mut kept = 0;
        for k in 0..bombs.len() {
            let b = bombs[k];
            if pushes_a_vertex(q, &b) {
                bombs[kept] = b;
                kept += 1;
            }
        }
        bombs.truncate(kept);
        bombs
    }

    /// Fills `scratch.bombs` with the bombs of stage `slot` whose sphere meets one of
    /// the lanes' boxes (finite), in bomb order.
    fn near_boxes(&self, slot: usize, boxes: &LaneBoxes, scratch: &mut NearScratch) {
        let NearScratch {
            cells,
            marks,
            bombs,
        } = scratch;
        let stage = &self.stage[slot];
        // A bit per bomb of the step: cells share bombs, and the list must come out in
        // bomb order, once each.
        marks.clear();
        marks.resize(stage.len().div_ceil(64), 0);
        for &i in &self.always {
            marks[i as usize / 64] |= 1 << (i % 64);
        }
        if self.dims[0] > 0 && self.meets_bounds(&boxes.all) {
            cells.clear();
            let whole = self.cell_range(boxes.all.0, boxes.all.1);
            let span: usize = whole.iter().map(|a| a[1] - a[0] + 1).product();
            if span <= FEW_CELLS {
                for_each_cell(self.dims, whole, |c| cells.push(c as u32));
            } else {
                // A spread-out block: only the cells near its fragments.
                for (lo, hi) in boxes.lanes.iter().filter(|b| self.meets_bounds(b)) {
                    for_each_cell(self.dims, self.cell_range(*lo, *hi), |c| {
                        cells.push(c as u32)
                    });
                }
                cells.sort_unstable();
                cells.dedup();
            }
            for &c in cells.iter() {
                let c = c as usize;
                for &i in &self.entries[self.starts[c] as usize..self.starts[c + 1] as usize] {
                    marks[i as usize / 64] |= 1 << (i % 64);
                }
            }
        }
        bombs.clear();
        for (w, &word) in marks.iter().enumerate() {
            let mut m = word;
            while m != 0 {
                let b = &stage[w * 64 + m.trailing_zeros() as usize];
                m &= m - 1;
                if boxes.reached(b) {
                    bombs.push(*b);
                }
            }
        }
    }

    /// Whether the box `[lo, hi]` meets the bounds of the gridded spheres.
    #[inline]
    fn meets_bounds(&self, (lo, hi): &([f32; 3], [f32; 3])) -> bool {
        (0..3).all(|a| lo[a] <= self.far[a] && hi[a] >= self.corner[a])
    }

    /// The bombs of the step, as indexed.
    pub fn len(&self) -> usize {
        self.stage[0].len()
    }

    /// True when no bomb pushes during the step.
    pub fn is_empty(&self) -> bool {
        self.stage[0].is_empty()
    }
}

/// Calls `f` with the index of every cell of the ranges `r` in a grid of `dims`.
#[inline(always)]
fn for_each_cell(dims: [usize; 3], r: [[usize; 2]; 3], mut f: impl FnMut(usize)) {
    for z in r[2][0]..=r[2][1] {
        for y in r[1][0]..=r[1][1] {
            let row = (z * dims[1] + y) * dims[0];
            for x in r[0][0]..=r[0][1] {
                f(row + x);
            }
        }
    }
}

/// The distance from `o` to the box `[lo, hi]`, computed as the lane body computes `d`
/// (`(dx·dx + dy·dy) + dz·dz`, then `√`) from per-axis gaps `lo − o` or `o − hi`: each
/// gap is at most the `|q − o|` of any vertex in the box, so (IEEE rounding being
/// monotone) the result is at most every vertex's `d`.
#[inline]
fn box_distance(o: [f32; 3], lo: [f32; 3], hi: [f32; 3]) -> f32 {
    let gap = |a: usize| {
        if o[a] < lo[a] {
            lo[a] - o[a]
        } else if o[a] > hi[a] {
            o[a] - hi[a]
        } else {
            0.0
        }
    };
    let (gx, gy, gz) = (gap(0), gap(1), gap(2));
    (gx * gx + gy * gy + gz * gz).sqrt()
}

/// Whether `b` pushes some vertex of some lane: `0 < d ≤ reach` with `d` computed by
/// the lane body's own operations (`bomb_sums_block`), so a bomb left out adds `+0.0`
/// in every lane.
#[inline(always)]
fn pushes_a_vertex<L: Lanes>(q: &[LaneVec3<L>; 3], b: &ActiveBomb) -> bool {
    let [ox, oy, oz] = b.origin;
    let mut pushed = 0;
    for v in q {
        let [qx, qy, qz] = v.0;
        let (dx, dy, dz) = (qx - L::splat(ox), qy - L::splat(oy), qz - L::splat(oz));
        let d = (dx * dx + dy * dy + dz * dz).sqrt();
        pushed |= L::splat(-1.0)
            .keep_where_in(d, 0.0, b.reach)
            .below_mask(0.0);
    }
    pushed != 0
}

/// The box of each lane's three vertices, and of all of them.
struct LaneBoxes {
    all: ([f32; 3], [f32; 3]),
    lanes: [([f32; 3], [f32; 3]); LANES],
}

impl LaneBoxes {
    /// Whether `b`'s sphere meets the box of some lane.
    #[inline]
    fn reached(&self, b: &ActiveBomb) -> bool {
        let (lo, hi) = self.all;
        box_distance(b.origin, lo, hi) <= b.reach
            && self
                .lanes
                .iter()
                .any(|(lo, hi)| box_distance(b.origin, *lo, *hi) <= b.reach)
    }
}

/// The boxes of the vertices `q`, or `None` when a coordinate is not finite.
#[inline(always)]
fn lane_boxes<L: Lanes>(q: &[LaneVec3<L>; 3]) -> Option<LaneBoxes> {
    let mut lanes = [([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]); LANES];
    let mut all = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    let mut finite = true;
    for v in q {
        for a in 0..3 {
            let row = v.0[a].to_row();
            for l in 0..LANES {
                let x = row[l];
                finite &= x.is_finite();
                lanes[l].0[a] = lanes[l].0[a].min(x);
                lanes[l].1[a] = lanes[l].1[a].max(x);
                all.0[a] = all.0[a].min(x);
                all.1[a] = all.1[a].max(x);
            }
        }
    }
    finite.then_some(LaneBoxes { all, lanes })
}
