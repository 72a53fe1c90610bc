// Software-adapter variant (WESL feature `subgroup_sums`, chosen by `KernelVariant` in
// crates/gpu/src/variant.rs): the sums of a dynamic window with subgroup broadcasts.
// On CPU drivers (lavapipe) a uniform read inside a loop is a gather of one address
// lane by lane; here each lane of a group of 8 reads one bomb and computes its fade,
// then every lane takes the 8 bombs in order by `subgroupBroadcast` (a register move
// on a CPU). See docs/performance.md.
//
// Bombs are summed in plan order, as the plain sums do; the lanes past `n` in the last
// group carry fade 0 and reach 0, so they add ±0 and the bits are the same. Needs
// `Features::SUBGROUP` and subgroups of at least 8 lanes (naga 30 rejects
// `enable subgroups;` and gates the builtins on the feature instead).

import package::shared::bomb::{VertexSums, add_bomb};
import package::shared::plan::{PLAN_MAX_BOMBS, bomb_fade};
import package::shared::window::plan;

// This invocation's lane within its group of 8 (every invocation must be active).
fn window_lane() -> u32 {
    return subgroupExclusiveAdd(1u) % 8u;
}

// One bomb broadcast from lane `j` of the group: `m0` = (origin, a), `m1` = (b, c,
// fade, reach).
fn add_lane_bomb(s: VertexSums, q0: vec3<f32>, q1: vec3<f32>, q2: vec3<f32>, m0: vec4<f32>, m1: vec4<f32>) -> VertexSums {
    return add_bomb(s, q0, q1, q2, m0.xyz, m0.w, m1.x, m1.y, m1.z, m1.w);
}

fn dynamic_sums(n: u32, t: f32, q0: vec3<f32>, q1: vec3<f32>, q2: vec3<f32>, lane: u32) -> VertexSums {
    var s = VertexSums(vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0));
    for (var g = 0u; g < n; g += 8u) {
        let k = g + lane;
        let bomb = plan.bombs[min(k, PLAN_MAX_BOMBS - 1u)];
        let fr = select(vec2<f32>(0.0), bomb_fade(bomb, t), k < n);
        let d = bomb.duration_abc;
        let m0 = vec4<f32>(bomb.origin_start.xyz, d.y);
        let m1 = vec4<f32>(d.z, d.w, fr.x, fr.y);
        // The lane index must be a constant: one call per lane.
        s = add_lane_bomb(s, q0, q1, q2, subgroupBroadcast(m0, 0u), subgroupBroadcast(m1, 0u));
        s = add_lane_bomb(s, q0, q1, q2, subgroupBroadcast(m0, 1u), subgroupBroadcast(m1, 1u));
        s = add_lane_bomb(s, q0, q1, q2, subgroupBroadcast(m0, 2u), subgroupBroadcast(m1, 2u));
        s = add_lane_bomb(s, q0, q1, q2, subgroupBroadcast(m0, 3u), subgroupBroadcast(m1, 3u));
        s = add_lane_bomb(s, q0, q1, q2, subgroupBroadcast(m0, 4u), subgroupBroadcast(m1, 4u));
        s = add_lane_bomb(s, q0, q1, q2, subgroupBroadcast(m0, 5u), subgroupBroadcast(m1, 5u));
        s = add_lane_bomb(s, q0, q1, q2, subgroupBroadcast(m0, 6u), subgroupBroadcast(m1, 6u));
        s = add_lane_bomb(s, q0, q1, q2, subgroupBroadcast(m0, 7u), subgroupBroadcast(m1, 7u));
    }
    return s;
}
