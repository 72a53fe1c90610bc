//! The reach grid's buffers and bind groups (issue 12): what `window_plan` lists,
//! `cull_grid` fills and `rk4_step_culled` reads (shaders/shared/cull.wesl).

use wgpu::util::DeviceExt;

use crate::chunk::{FragmentChunk, entire, first_bytes};
use crate::kernels::Kernels;
use crate::layout::{CullHeader, CullParams, StepParams};

/// Grid cells per bomb the buffers hold (plus a floor), and the most cells, so memory
/// stays linear in the bomb capacity.
const CELLS_PER_BOMB: u64 = 8;
const CELLS_FLOOR: u64 = 4096;
const CELLS_MAX: u64 = 1 << 20;
/// Cell entries per bomb the buffers hold (a gridded sphere meets at most 9³ cells;
/// a step whose entries do not fit sums every pushing bomb instead).
const ENTRIES_PER_BOMB: u64 = 128;

/// The reach grid's device buffers, and the bind groups of `cull_grid` and of
/// `rk4_step_culled` per chunk when culling is on.
#[derive(Debug)]
pub(super) struct CullBuffers {
    /// [`CullParams`] (uniform of `window_plan`).
    pub params: wgpu::Buffer,
    /// `struct CullLists`: [`CullHeader`], then the lists.
    pub lists: wgpu::Buffer,
    /// `cull_grid`'s bind group and per chunk `rk4_step_culled`'s, when culling is on.
    pub binds: Option<(wgpu::BindGroup, Vec<wgpu::BindGroup>)>,
}

/// What the culled kernels bind that the simulation already has.
pub(super) struct CullInputs<'a> {
    pub device: &'a wgpu::Device,
    pub kernels: &'a Kernels,
    pub bombs: &'a wgpu::Buffer,
    pub params: &'a wgpu::Buffer,
    pub chunks: &'a [FragmentChunk],
}

impl CullBuffers {
    /// `params.min_bombs == u32::MAX` turns culling off: the buffers are then minimal
    /// (the planner still binds them) and nothing is bound to the culled kernels.
    pub fn new(input: &CullInputs<'_>, params: CullParams) -> CullBuffers {
        let device = input.device;
        let on = params.min_bombs != u32::MAX;
        let words = if on {
            params.list_words()
        } else {
            (size_of::<CullHeader>() / 4 + 4) as u64
        };
        let storage = |label, bytes: u64| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: bytes.max(16),
                usage: wgpu::BufferUsages::STORAGE,
                mapped_at_creation: false,
            })
        };
        let lists = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("cull lists"),
            size: words * 4,
            // Read back by tests and benchmarks (`download_cull_header`).
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("cull params"),
            contents: bytemuck::bytes_of(&params),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let binds = on.then(|| {
            let cells = u64::from(params.max_cells);
            let starts = storage("cull cell starts", (cells + 1) * 4);
            let fill = storage("cull cell fill", cells * 4);
            let entries = storage("cull cell entries", u64::from(params.max_entries) * 4);
            let kernels = input.kernels.cull(device);
            let grid = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("cull_grid"),
                layout: &kernels.grid_layout,
                entries: &[
                    entire(0, &lists),
                    entire(2, &starts),
                    entire(3, &fill),
                    entire(4, &entries),
                ],
            });
            let steps = input
                .chunks
                .iter()
                .map(|c| {
                    device.create_bind_group(&wgpu::BindGroupDescriptor {
                        label: Some("rk4_step_culled"),
                        layout: &kernels.step_layout,
                        entries: &[
                            entire(0, &c.rest),
                            entire(1, &c.state),
                            entire(2, input.bombs),
                            first_bytes(4, input.params, size_of::<StepParams>() as u64),
                            entire(5, &c.info),
                            entire(6, &lists),
                            entire(7, &starts),
                            entire(8, &entries),
                        ],
                    })
                })
                .collect();
            (grid, steps)
        });
        CullBuffers {
            params: uniform,
            lists,
            binds,
        }
    }
}

/// The grid's sizes for `capacity` bombs under a storage binding of `max_binding`
/// bytes, culling from `min_bombs` pushing bombs with margin `margin`.
pub(super) fn cull_params(
    capacity: u64,
    max_binding: u64,
    margin: f32,
    min_bombs: u32,
) -> CullParams {
    let words = max_binding / 4;
    let cells = (capacity * CELLS_PER_BOMB)
        .clamp(CELLS_FLOOR, CELLS_MAX)
        .min(words - 1);
    let entries = (capacity * ENTRIES_PER_BOMB + CELLS_FLOOR).min(words);
    CullParams {
        margin,
        min_bombs,
        max_cells: cells as u32,
        max_entries: entries.min(u64::from(u32::MAX)) as u32,
        capacity: capacity.min(u64::from(u32::MAX) / 8) as u32,
        pad: [0; 3],
    }
}
