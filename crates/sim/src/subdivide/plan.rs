//! How each triangle of a mesh is cut (docs/model.md §1): its level `n_t` and where its
//! `n_t²` fragments start in fragment order. A uniform level is the trivial plan, held
//! without a per-triangle table; per-triangle levels are the room docs/model.md §7's
//! adaptive subdivision needs.

use std::ops::Range;

/// The level of every triangle and the first fragment of each.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SubdivisionPlan {
    triangles: usize,
    levels: Levels,
}

#[derive(Clone, Debug, PartialEq, Eq)]
enum Levels {
    /// Every triangle at level `n`.
    Uniform(u32),
    /// Triangle `t` at `level[t]`, its fragments `first[t]..first[t + 1]`.
    PerTriangle { level: Vec<u32>, first: Vec<usize> },
}

/// Fragments of one triangle at level `n`: `n²`.
fn per_triangle(n: u32) -> usize {
    n as usize * n as usize
}

impl SubdivisionPlan {
    /// Every one of `triangles` triangles at level `n` (at least 1).
    pub fn uniform(triangles: usize, n: u32) -> Self {
        Self {
            triangles,
            levels: Levels::Uniform(n.max(1)),
        }
    }

    /// Triangle `t` at level `levels[t]` (each at least 1).
    pub fn per_triangle(levels: Vec<u32>) -> Self {
        let level: Vec<u32> = levels.into_iter().map(|n| n.max(1)).collect();
        let mut first = Vec::with_capacity(level.len() + 1);
        first.push(0);
        for &n in &level {
            first.push(first[first.len() - 1] + per_triangle(n));
        }
        Self {
            triangles: level.len(),
            levels: Levels::PerTriangle { level, first },
        }
    }

    /// Number of triangles planned.
    pub fn triangles(&self) -> usize {
        self.triangles
    }

    /// The level of triangle `t`.
    pub fn level(&self, t: usize) -> u32 {
        match &self.levels {
            Levels::Uniform(n) => *n,
            Levels::PerTriangle { level, .. } => level[t],
        }
    }

    /// The level every triangle has, if they all have one.
    pub fn uniform_level(&self) -> Option<u32> {
        match &self.levels {
            Levels::Uniform(n) => Some(*n),
            Levels::PerTriangle { .. } => None,
        }
    }

    /// The fragments triangle `t` becomes, in fragment order.
    pub fn fragments_of(&self, t: usize) -> Range<usize> {
        match &self.levels {
            Levels::Uniform(n) => t * per_triangle(*n)..(t + 1) * per_triangle(*n),
            Levels::PerTriangle { first, .. } => first[t]..first[t + 1],
        }
    }

    /// Number of fragments of the whole mesh.
    pub fn fragment_count(&self) -> usize {
        match &self.levels {
            Levels::Uniform(n) => self.triangles * per_triangle(*n),
            Levels::PerTriangle { first, .. } => first[self.triangles],
        }
    }

    /// The triangle fragment `i` was cut from (`i` below [`Self::fragment_count`]).
    pub fn triangle_of(&self, i: usize) -> usize {
        match &self.levels {
            Levels::Uniform(n) => i / per_triangle(*n),
            Levels::PerTriangle { first, .. } => first.partition_point(|&f| f <= i) - 1,
        }
    }
}
