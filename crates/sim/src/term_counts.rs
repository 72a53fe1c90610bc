//! How many bomb terms a step sums and how many of them are non-zero (issue 12's
//! culling efficiency), counted in a separate pass so the step itself pays nothing.
//! `exploder bench --scene` reports them per fragment-step.

use std::borrow::Cow;

use glam::Vec3;

use crate::bomb::ActiveBomb;
use crate::fragments::LANES;
use crate::lanes::{F8, LaneVec3};
use crate::reach_grid::NearScratch;
use crate::simulation::Simulation;
use crate::spatial_order::block_order;
use crate::stage::{Stage, StageTimes};
use crate::window_plan::StageBombs;

/// Bomb terms of the fragments of a run of steps.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TermCounts {
    /// Fragment-steps counted.
    pub fragment_steps: u64,
    /// Bombs the engine sums for them (culled, or every active bomb with culling off).
    pub summed: u64,
    /// Bombs that push one of their vertices (`0 < d ≤ reach`), the least any exact
    /// culling could sum.
    pub nonzero: u64,
}

impl TermCounts {
    /// Adds `o`.
    pub fn add(&mut self, o: TermCounts) {
        self.fragment_steps += o.fragment_steps;
        self.summed += o.summed;
        self.nonzero += o.nonzero;
    }

    /// Summed terms per fragment-step.
    pub fn summed_per_fragment_step(&self) -> f64 {
        self.summed as f64 / self.fragment_steps.max(1) as f64
    }

    /// Non-zero terms per fragment-step.
    pub fn nonzero_per_fragment_step(&self) -> f64 {
        self.nonzero as f64 / self.fragment_steps.max(1) as f64
    }
}

impl Simulation {
    /// The terms of the next step's first stage (at `t`, the fragments where they are),
    /// as the block loop would sum them with this simulation's culling setting.
    pub fn next_step_term_counts(&self) -> TermCounts {
        let st = StageTimes::of_step(self.steps(), self.step_size());
        let mut stage = StageBombs::default();
        stage.prepare_culled(self.bombs(), &st, self.cull());
        let frags = &self.fragments;
        // Blocks as the step packs them: culled steps run in the spatial order.
        let sorted = match self.spatial_order_made() {
            _ if !stage.culled() => None,
            Some(made) => made.ids().map(Cow::Borrowed),
            None => block_order(frags).map(Cow::Owned),
        };
        let order = sorted.unwrap_or_else(|| (0..frags.len() as u32).collect());
        let mut scratch = NearScratch::default();
        let mut counts = TermCounts::default();
        for ids in order.chunks(LANES) {
            let ids: Vec<usize> = ids.iter().map(|&i| i as usize).collect();
            let verts: Vec<[Vec3; 3]> = ids.iter().map(|&i| frags.vertices(i)).collect();
            // Lanes past the end repeat the last fragment (their box adds nothing).
            let q: [LaneVec3<F8>; 3] = std::array::from_fn(|j| {
                LaneVec3(std::array::from_fn(|a| {
                    F8(std::array::from_fn(|l| verts[l.min(verts.len() - 1)][j][a]))
                }))
            });
            let near = stage.near(Stage::Start, &q, &mut scratch);
            counts.fragment_steps += verts.len() as u64;
            counts.summed += (near.len() * verts.len()) as u64;
            for v in &verts {
                counts.nonzero += near.iter().filter(|b| pushes(b, v)).count() as u64;
            }
        }

        counts
    }
}

/// Whether `b` pushes one of the vertices `v` (`0 < d ≤ reach`, `d` as the engines
/// compute it).
fn pushes(b: &ActiveBomb, v: &[Vec3; 3]) -> bool {
    v.iter().any(|q| {
        let [ox, oy, oz] = b.origin;
        let (dx, dy, dz) = (q.x - ox, q.y - oy, q.z - oz);
        let d = (dx * dx + dy * dy + dz * dz).sqrt();
        d > 0.0 && d <= b.reach
    })
}
