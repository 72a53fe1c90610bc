//! The reach grid's buffers and bind groups (issue 12): what `window_plan` lists,
//! the fill passes (`cull_clear` … `cull_scatter`, `cull_sort`) fill and
//! `rk4_step_culled` reads (shaders/shared/cull.wesl).

use wgpu::util::DeviceExt;

use super::options::CULL_ENTRIES_PER_BOMB;
use crate::chunk::{FragmentChunk, RigidShared, culled_bind};
use crate::kernels::Kernels;
use crate::layout::{CullHeader, CullParams};

/// Grid cells per bomb the buffers hold (plus a floor), and the most cells, so memory
/// stays linear in the bomb capacity.
const CELLS_PER_BOMB: u64 = 8;
const CELLS_FLOOR: u64 = 4096;
const CELLS_MAX: u64 = 1 << 20;

/// The reach grid's device buffers, and the bind groups of the fill passes and of
/// `rk4_step_culled` per chunk when culling is on.
#[derive(Debug)]
pub(super) struct CullBuffers {
    /// [`CullParams`] (uniform of `window_plan`).
    pub params: wgpu::Buffer,
    /// `struct CullLists`: [`CullHeader`], then the lists.
    pub lists: wgpu::Buffer,
    /// The fill passes' bind group and per chunk `rk4_step_culled`'s (or
    /// `rigid_step_culled`'s, with §5 extensions), when culling is on.
    pub binds: Option<(wgpu::BindGroup, Vec<wgpu::BindGroup>)>,
    /// Bombs the lists hold at most ([`CullParams::capacity`]).
    capacity: u64,
    /// `starts` and `entries`, for readback by tests (`download_cull_cells`).
    pub cells: Option<(wgpu::Buffer, wgpu::Buffer)>,
}

/// What the culled kernels bind that the simulation already has.
pub(super) struct CullInputs<'a> {
    pub device: &'a wgpu::Device,
    pub kernels: &'a Kernels,
    pub bombs: &'a wgpu::Buffer,
    pub params: &'a wgpu::Buffer,
    pub chunks: &'a [FragmentChunk],
    /// With §5 extensions on: the chunks bind `rigid_step_culled` instead.
    pub rigid: Option<&'a RigidShared<'a>>,
}

/// Device bytes of the reach grid per bomb slot, the floors and caps of [`cull_params`]
/// aside: the lists (7 words: the pushing, global and gridded lists and the spheres'
/// 4), the cells' starts and fill ([`CELLS_PER_BOMB`] each) and the entries
/// ([`CULL_ENTRIES_PER_BOMB`] by default).
pub const GRID_BYTES_PER_SLOT: u64 = 4 * (7 + 2 * CELLS_PER_BOMB + CULL_ENTRIES_PER_BOMB as u64);

/// Workgroups of the grid build's strided passes at most (64 threads each, looping
/// over their share): enough for the bombs of a ball step, few enough that the steps
/// that read no grid do not pay for many empty workgroups.
const STRIDE_GROUPS_MAX: u64 = 64;

impl CullBuffers {
    /// Workgroups of 64 threads for the grid build's strided passes: one thread per
    /// bomb the lists hold, at most [`STRIDE_GROUPS_MAX`] workgroups.
    pub fn stride_groups(&self) -> u32 {
        self.capacity.div_ceil(64).clamp(1, STRIDE_GROUPS_MAX) as u32
    }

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
        // `starts` and `entries` are read back by tests (`download_cull_cells`).
        let storage = |label, bytes: u64| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: bytes.max(16),
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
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
        let mut cells_out = None;
        let binds = on.then(|| {
            let cells = u64::from(params.max_cells);
            let starts = storage("cull cell starts", (cells + 1) * 4);
            let fill = storage("cull cell fill", cells * 4);
            let entries = storage("cull cell entries", u64::from(params.max_entries) * 4);
            cells_out = Some((starts.clone(), entries.clone()));
            let kernels = input.kernels.cull(device);
            let grid = kernels.grid_layout.bind(
                device,
                &[
                    ("lists", &lists),
                    ("starts", &starts),
                    ("fill", &fill),
                    ("entries", &entries),
                ],
            );
            // `rigid_step_culled` with §5 extensions, else `rk4_step_culled`.
            let layout = match input.rigid {
                Some(r) => &r.kernels.culled(device).0,
                None => &kernels.step_layout,
            };
            let cells = [
                ("lists", &lists),
                ("starts", &starts),
                ("entries", &entries),
            ];
            let steps = input
                .chunks
                .iter()
                .map(|c| {
                    culled_bind(
                        device,
                        layout,
                        c,
                        input.rigid,
                        input.bombs,
                        input.params,
                        cells,
                    )
                })
                .collect();
            (grid, steps)
        });
        CullBuffers {
            params: uniform,
            lists,
            binds,
            cells: cells_out,
            capacity: u64::from(params.capacity),
        }
    }
}

/// The grid's sizes for `capacity` bombs under a storage binding of `max_binding`
/// bytes, culling from `min_bombs` pushing bombs with margin `margin`, gridding the
/// spheres narrower than `wide` ([`CullParams::wide`]), with `entries_per_bomb` cell
/// entries per bomb slot (plus a floor).
pub(super) fn cull_params(
    capacity: u64,
    max_binding: u64,
    margin: f32,
    min_bombs: u32,
    wide: f32,
    entries_per_bomb: u64,
) -> CullParams {
    let words = max_binding / 4;
    let cells = (capacity * CELLS_PER_BOMB)
        .clamp(CELLS_FLOOR, CELLS_MAX)
        .min(words - 1);
    let entries = (capacity.saturating_mul(entries_per_bomb) + CELLS_FLOOR).min(words);
    CullParams {
        margin,
        min_bombs,
        max_cells: cells as u32,
        max_entries: entries.min(u64::from(u32::MAX)) as u32,
        capacity: capacity.min(u64::from(u32::MAX) / 8) as u32,
        wide,
        pad: [0; 2],
    }
}

#[cfg(test)]
mod tests {
    use super::{CULL_ENTRIES_PER_BOMB, GRID_BYTES_PER_SLOT, cull_params};

    /// The buffers `CullBuffers::new` makes for 100 000 bomb slots under a large
    /// binding come to `GRID_BYTES_PER_SLOT` per slot, up to the fixed floor.
    #[test]
    fn grid_bytes_per_slot_are_what_the_buffers_hold() {
        assert_eq!(GRID_BYTES_PER_SLOT, 604);
        let slots = 100_000u64;
        let p = cull_params(slots, 1 << 31, 0.1, 1, 16.0, CULL_ENTRIES_PER_BOMB.into());
        let cells = u64::from(p.max_cells);
        let bytes = 4 * (p.list_words() + (cells + 1) + cells + u64::from(p.max_entries));
        let header = bytes - slots * GRID_BYTES_PER_SLOT;
        assert!(header < 20_000, "{bytes} bytes: {header} over 604 per slot");
    }
}
