// The sums of a dynamic window (`DYNAMIC_COUNT`) for `rk4_steps`, appended to
// rk4_step.wgsl when the device has no subgroup operations (or on real GPUs, where a
// uniform read at a loop index is already one load for all lanes). Twin of the bomb
// loop of `accel_block` (crates/sim/src/accel.rs): bombs in plan order, each bomb's
// fade from `bomb_fade`. window_sum_subgroup.wgsl gives the same bits.

// Unused here: the subgroup variant's lane within its group of 8.
fn window_lane() -> u32 {
    return 0u;
}

fn dynamic_window_sums(n: u32, t: f32, q0: vec3<f32>, q1: vec3<f32>, q2: vec3<f32>, lane: u32) -> WindowSums {
    var s = WindowSums(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0));
    for (var k = 0u; k < n; k++) {
        let bomb = plan.bombs[k];
        let fr = bomb_fade(bomb, t);
        let d = bomb.duration_abc;
        s = add_bomb(s, q0, q1, q2, bomb.origin_start.xyz, d.y, d.z, d.w, fr.x, fr.y);
    }
    return s;
}
