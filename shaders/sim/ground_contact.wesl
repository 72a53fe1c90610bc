// The ground contact pass of docs/model.md §5.5, one thread per fragment lane: after the RK4
// step (`rigid_step`, or `rigid_window` over a GPU-made plan) and the ball contact, in
// the scenes stepped one step at a time. The fused `rigid_window` applies the same
// contact (`touch_ground`) after each of its steps in registers. WESL feature
// `rotation`. Twin of crates/sim/src/ground_contact.rs.

import package::shared::fragments::{LANES, load_body, load_lane};
import package::shared::ground::touch_ground;
import package::shared::physics::physics;
import package::shared::rigid::{body_of, load_rigid, store_rigid};
import package::shared::step::{ChunkInfo, WORKGROUP, thread_index};

@group(0) @binding(5) var<uniform> chunk: ChunkInfo;

@compute @workgroup_size(WORKGROUP)
fn ground_contact(
    @builtin(workgroup_id) wid: vec3<u32>,
    @builtin(num_workgroups) nwg: vec3<u32>,
    @builtin(local_invocation_index) lid: u32,
) {
    let ph = physics;
    let lanes = chunk.blocks * LANES;
    let i = thread_index(wid, nwg, lid);
    let k = min(i, max(lanes, 1u) - 1u);
    let f = load_lane(k);
    let y = touch_ground(body_of(f, load_body(k)), load_rigid(k, f), ph);
    if (i < lanes) {
        store_rigid(i, y);
    }
}
