// One rigid RK4 step per fragment (docs/model.md §5.3–5.4), bombs read from the bomb buffer and
// tested for activity here, as `rk4_step` does: the scenes with §5 extensions on, per
// step (ball scenes; too many bombs for a window). The ground contact is the
// `ground_contact` pass that follows the ball's. WESL feature `rotation`; with `culled`
// (issue 12) each stage sums only its fragment's cell of the reach grid, as
// `rk4_step_culled` does, for the same bits. Twin of `rigid_fragment` /
// `moving_fragment` (crates/sim/src/rigid_step.rs).

@if(!culled) import package::shared::bombs_buffer::{Stage, buffer_bombs};
@if(culled) import package::shared::bombs_culled::{Grid, Stage, read_grid};
import package::shared::fragments::{LANES, load_body, load_lane};
import package::shared::physics::physics;
import package::shared::rigid::{Whole, body_of, load_rigid, rigid_stages, store_rigid};
import package::shared::step::{ChunkInfo, Control, StepParams, WORKGROUP, thread_index};

@if(!culled) @group(0) @binding(3) var<storage, read> control: Control;
@group(0) @binding(4) var<uniform> step: StepParams;
@group(0) @binding(5) var<uniform> chunk: ChunkInfo;

// What every stage's `Stage` carries besides its time: the bomb count, or the grid.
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
fn rigid_step(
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
    let whole = Whole(physics.gravity.xyz, physics.drag, physics.angular_drag, physics.spin_cap, physics.turn_cos, physics.turn_sin);
    let lanes = chunk.blocks * LANES;
    let n = bomb_source();
    // Threads past the chunk's end step a copy of its last lane and store nothing.
    let i = thread_index(wid, nwg, lid);
    let k = min(i, max(lanes, 1u) - 1u);
    let f = load_lane(k);
    let b = body_of(f, load_body(k));
    let y = rigid_stages(b, whole, load_rigid(k, f), h, hh, h6, Stage(t0, n), Stage(t_half, n), Stage(t1, n));
    if (i < lanes) {
        store_rigid(i, y);
    }
}
