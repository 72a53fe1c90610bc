//! The culled ball step's pipelines (issue 12): `cull_grid`, `cull_sort` and
//! `rk4_step_culled`.

use super::{STEP_SLOT, module, pipeline, storage, uniform};
use exploder_shaders::sim;

/// `cull_grid` and `rk4_step_culled` with their bind group layouts.
#[derive(Debug)]
pub struct CullKernels {
    /// Layout of `cull_grid`: lists, starts, fill, entries.
    pub grid_layout: wgpu::BindGroupLayout,
    /// `cull_grid` (one workgroup).
    pub grid: wgpu::ComputePipeline,
    /// `cull_sort` (same layout as `cull_grid`), dispatched after it.
    pub sort: wgpu::ComputePipeline,
    /// Layout of `rk4_step_culled`: rest, state, bombs, step, chunk, lists, starts,
    /// entries.
    pub step_layout: wgpu::BindGroupLayout,
    /// `rk4_step_culled`.
    pub step: wgpu::ComputePipeline,
}

impl CullKernels {
    /// Compiles both. Errors surface through the caller's error scope.
    pub fn new(device: &wgpu::Device) -> Self {
        let grid_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("cull_grid"),
            entries: &[
                storage(0, true),
                storage(2, false),
                storage(3, false),
                storage(4, false),
            ],
        });
        let step_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("rk4_step_culled"),
            entries: &[
                storage(0, true),
                storage(1, false),
                storage(2, true),
                uniform(4, STEP_SLOT),
                uniform(5, None),
                storage(6, true),
                storage(7, true),
                storage(8, true),
            ],
        });
        let grid_module = module(device, "cull_grid", sim::CULL_GRID);
        let grid = pipeline(device, &grid_layout, &grid_module, "cull_grid");
        let sort_module = module(device, "cull_sort", sim::CULL_SORT);
        let sort = pipeline(device, &grid_layout, &sort_module, "cull_sort");
        let step = pipeline(
            device,
            &step_layout,
            &module(device, "rk4_step_culled", sim::RK4_STEP_CULLED),
            "rk4_step_culled",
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
