// One RK4 step per fragment over the bombs that can reach it (issue 12): the culled
// twin of `rk4_step`, dispatched by `window_plan` once a ball step has
// `CullParams::min_bombs` pushing bombs, after the fill passes and `cull_sort`. Same
// bits as `rk4_step` (shaders/shared/bombs_culled.wesl says why). Twin of the culled
// block loop (`StageBombs::near`, crates/sim/src/rk4_window.rs).

import package::shared::bombs_culled::{Stage, read_grid};
import package::shared::fragments::{LANES, load_lane, store_state};
import package::shared::rk4::rk4_stages;
import package::shared::step::{ChunkInfo, StepParams, WORKGROUP, thread_index};

@group(0) @binding(4) var<uniform> step: StepParams;
@group(0) @binding(5) var<uniform> chunk: ChunkInfo;

// One thread per fragment lane.
@compute @workgroup_size(WORKGROUP)
fn rk4_step_culled(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    // Uniforms and the grid header are read first, outside control flow.
    let h = step.h;
    let hh = step.hh;
    let h6 = step.h6;
    let t0 = step.t0;
    let t_half = step.t_half;
    let t1 = step.t1;
    let lanes = chunk.blocks * LANES;
    let grid = read_grid();
    // Threads past the chunk's end step a copy of its last lane and store nothing.
    let i = thread_index(wid, nwg, lid);
    let f = load_lane(min(i, max(lanes, 1u) - 1u));
    let st = rk4_stages(f, h, hh, h6, Stage(t0, grid), Stage(t_half, grid), Stage(t1, grid));
    if (i < lanes) {
        store_state(i, st.x, st.u);
    }
}
