// One RK4 step per fragment (docs/model.md §3), bombs read from the bomb buffer and tested for
// activity here: used when the GPU may have spawned bombs the host does not know (ball
// scenes), or too many bombs push at once for a window. Twin of `rk4_fragment`
// (crates/sim/src/rk4_step.rs). With WESL feature `culled` (artifact `rk4_step_culled`,
// issue 12) each stage sums only its fragment's cell of the reach grid: `window_plan`
// dispatches it once a ball step has `CullParams::min_bombs` pushing bombs, after the
// fill passes and `cull_sort`. Same bits (shaders/shared/bombs_culled.wesl says why).
// Twin of the culled block loop (`StageBombs::near`, crates/sim/src/rk4_window.rs).

@if(!culled) import package::shared::bombs_buffer::{Stage, buffer_bombs};
@if(culled) import package::shared::bombs_culled::{Grid, Stage, read_grid};
import package::shared::fragments::{LANES, load_lane, store_state};
import package::shared::rk4::rk4_stages;
import package::shared::step::{ChunkInfo, Control, StepParams, WORKGROUP, thread_index};

@if(!culled) @group(0) @binding(3) var<storage, read> control: Control;
@group(0) @binding(4) var<uniform> step: StepParams;
@group(0) @binding(5) var<uniform> chunk: ChunkInfo;

// What every stage's `Stage` carries besides its time: the bomb count, or the grid
// header (read once per thread, outside control flow).
@if(!culled)
fn bomb_source() -> u32 {
    return buffer_bombs(control.bomb_count);
}
@if(culled)
fn bomb_source() -> Grid {
    return read_grid();
}

// One thread per fragment lane.
@compute @workgroup_size(WORKGROUP)
fn rk4_step(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    // Uniforms are read first, outside control flow (docs/performance.md).
    let h = step.h;
    let hh = step.hh;
    let h6 = step.h6;
    let t0 = step.t0;
    let t_half = step.t_half;
    let t1 = step.t1;
    let lanes = chunk.blocks * LANES;
    let n = bomb_source();
    // Threads past the chunk's end step a copy of its last lane and store nothing.
    let i = thread_index(wid, nwg, lid);
    let f = load_lane(min(i, max(lanes, 1u) - 1u));
    let st = rk4_stages(f, h, hh, h6, Stage(t0, n), Stage(t_half, n), Stage(t1, n));
    if (i < lanes) {
        store_state(i, st.x, st.u);
    }
}
