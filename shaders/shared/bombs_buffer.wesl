// Bomb source of `rk4_step` and `accel_probe`: the bombs are read from the bomb buffer
// (which the ball may have grown on the GPU) and tested for activity here. Twin of
// `bomb_acceleration`'s bomb loop (crates/sim/src/rk4_step.rs).

import package::shared::bomb::{Bomb, VertexSums, add_bomb, bomb_envelope};

@group(0) @binding(2) var<storage, read> bombs: array<Bomb>;

// The bombs at one stage: time `t`, the first `n` bombs of the buffer.
struct Stage {
    t: f32,
    n: u32,
}

// How many bombs the buffer holds of the `count` the kernel was told.
fn buffer_bombs(count: u32) -> u32 {
    return min(count, arrayLength(&bombs));
}

// The bombs' per-vertex sums at `q0`, `q1`, `q2`.
fn bomb_sums(stage: Stage, q0: vec3<f32>, q1: vec3<f32>, q2: vec3<f32>) -> VertexSums {
    var s = VertexSums(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0));
    for (var k = 0u; k < stage.n; k++) {
        s = add_if_active(s, stage.t, bombs[k], q0, q1, q2);
    }
    return s;
}

// `s` plus the terms of `bomb` at time `t`, when it pushes then (`bomb_envelope`; also
// the culled source's, `bombs_culled.wesl`).
fn add_if_active(s: VertexSums, t: f32, bomb: Bomb, q0: vec3<f32>, q1: vec3<f32>, q2: vec3<f32>) -> VertexSums {
    let env = bomb_envelope(bomb.start, bomb.duration, bomb.expansion, t);
    // Uniform across the dispatch in `bomb_sums`: every thread skips the same bombs.
    if (!env.pushes) {
        return s;
    }
    let o = vec3<f32>(bomb.ox, bomb.oy, bomb.oz);
    return add_bomb(s, q0, q1, q2, o, bomb.a, bomb.b, bomb.c, env.fade, env.limit);
}
