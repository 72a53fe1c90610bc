//! The culled ball step's pipelines (issue 12): the grid build (`cull_clear`,
//! `cull_count`, `cull_scan`, `cull_scatter`, then `cull_sort`) and `rk4_step_culled`.

use super::{STEP_SLOT, labelled_pipeline, module, pipeline, storage, uniform};
use exploder_shaders::sim;

/// The bindings of a culled step (`rk4_step_culled`, and `rigid_step_culled` before
/// its rigid ones): rest, state, bombs, step, chunk, the grid's lists, starts, entries.
pub(super) fn culled_step_entries() -> Vec<wgpu::BindGroupLayoutEntry> {
    vec![
        storage(0, true),
        storage(1, false),
        storage(2, true),
        uniform(4, STEP_SLOT),
        uniform(5, None),
        storage(6, true),
        storage(7, true),
        storage(8, true),
    ]
}

/// The grid build's passes and `rk4_step_culled`, with their bind group layouts.
#[derive(Debug)]
pub struct CullKernels {
    /// Layout of the grid build: lists, starts, fill, entries.
    pub grid_layout: wgpu::BindGroupLayout,
    /// `cull_clear`, `cull_count` (any number of workgroups), `cull_scan` (one),
    /// `cull_scatter` (any number), in that order.
    pub grid: [wgpu::ComputePipeline; 4],
    /// `cull_sort` (same layout), dispatched after them.
    pub sort: wgpu::ComputePipeline,
    /// Layout of `rk4_step_culled`: rest, state, bombs, step, chunk, lists, starts,
    /// entries.
    pub step_layout: wgpu::BindGroupLayout,
    /// `rk4_step_culled`.
    pub step: wgpu::ComputePipeline,
}

impl CullKernels {
    /// Compiles them all. Errors surface through the caller's error scope.
    pub fn new(device: &wgpu::Device) -> Self {
        let grid_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("cull fill"),
            entries: &[
                storage(0, true),
                storage(2, false),
                storage(3, false),
                storage(4, false),
            ],
        });
        let step_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("rk4_step_culled"),
            entries: &culled_step_entries(),
        });
        let grid = [
            ("cull_clear", sim::CULL_CLEAR),
            ("cull_count", sim::CULL_COUNT),
            ("cull_scan", sim::CULL_SCAN),
            ("cull_scatter", sim::CULL_SCATTER),
        ]
        .map(|(name, source)| pipeline(device, &grid_layout, &module(device, name, source), name));
        let sort_module = module(device, "cull_sort", sim::CULL_SORT);
        let sort = pipeline(device, &grid_layout, &sort_module, "cull_sort");
        let step_module = module(device, "rk4_step_culled", sim::RK4_STEP_CULLED);
        let step = labelled_pipeline(
            device,
            &step_layout,
            &step_module,
            "rk4_step",
            "rk4_step_culled",
            &[],
        );
        Self {
            grid_layout,
            grid,
            sort,
            step_layout,
            step,
        }
    }
}
