//! The culled ball step's pipelines (issue 12): the grid build (`cull_clear`,
//! `cull_count`, `cull_scan`, `cull_scatter`, then `cull_sort`) and `rk4_step_culled`.

use super::{alone, pipeline};
use crate::bindings::Layout;
use exploder_shaders::sim;

/// The grid build's passes and `rk4_step_culled`, with their bind group layouts.
#[derive(Debug)]
pub struct CullKernels {
    /// Layout of the grid build, one bind group for every pass.
    pub grid_layout: Layout,
    /// `cull_clear`, `cull_count` (any number of workgroups), `cull_scan` (one),
    /// `cull_scatter` (any number), in that order.
    pub grid: [wgpu::ComputePipeline; 4],
    /// `cull_sort` (same layout), dispatched after them.
    pub sort: wgpu::ComputePipeline,
    /// Layout of `rk4_step_culled`.
    pub step_layout: Layout,
    /// `rk4_step_culled`.
    pub step: wgpu::ComputePipeline,
}

impl CullKernels {
    /// Compiles them all. Errors surface through the caller's error scope.
    pub fn new(device: &wgpu::Device) -> Self {
        let passes = [
            sim::CULL_CLEAR,
            sim::CULL_COUNT,
            sim::CULL_SCAN,
            sim::CULL_SCATTER,
        ];
        let mut shared = passes.to_vec();
        shared.push(sim::CULL_SORT);
        let grid_layout = Layout::new(device, "cull fill", &shared);
        let grid = passes.map(|k| pipeline(device, &grid_layout, k));
        let sort = pipeline(device, &grid_layout, sim::CULL_SORT);
        let (step_layout, step) = alone(device, sim::RK4_STEP_CULLED);
        Self {
            grid_layout,
            grid,
            sort,
            step_layout,
            step,
        }
    }
}
