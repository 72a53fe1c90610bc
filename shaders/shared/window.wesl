// The window of bombs that `rk4_window` steps over: its plan, bound as a uniform, and
// the pipeline constants that specialise it to a count.

import package::shared::plan::{StepPlan, WindowBomb};

@group(0) @binding(6) var<uniform> plan: StepPlan;

// Bombs of the window when the pipeline is specialised to a count (the window is then
// copied to registers slot by slot, `load_window`); `DYNAMIC_COUNT` reads `plan.count`
// instead. Set by `Kernels::window` (crates/gpu/src/kernels.rs).
override BOMBS: u32 = 0u;
override DYNAMIC_COUNT: bool = true;

// An unrolled window's bombs, read once per thread before the steps. Keep the length in
// sync with `UNROLLED_MAX` in crates/gpu/src/plan.rs.
struct Window {
    bombs: array<WindowBomb, 16>,
}

// Slots are indexed by literals and kept by `BOMBS > k` (folded per pipeline), never by
// a loop counter, so they stay in registers (see docs/performance.md).
fn load_window() -> Window {
    var w: Window;
    if (BOMBS > 0u) { w.bombs[0] = plan.bombs[0]; }
    if (BOMBS > 1u) { w.bombs[1] = plan.bombs[1]; }
    if (BOMBS > 2u) { w.bombs[2] = plan.bombs[2]; }
    if (BOMBS > 3u) { w.bombs[3] = plan.bombs[3]; }
    if (BOMBS > 4u) { w.bombs[4] = plan.bombs[4]; }
    if (BOMBS > 5u) { w.bombs[5] = plan.bombs[5]; }
    if (BOMBS > 6u) { w.bombs[6] = plan.bombs[6]; }
    if (BOMBS > 7u) { w.bombs[7] = plan.bombs[7]; }
    if (BOMBS > 8u) { w.bombs[8] = plan.bombs[8]; }
    if (BOMBS > 9u) { w.bombs[9] = plan.bombs[9]; }
    if (BOMBS > 10u) { w.bombs[10] = plan.bombs[10]; }
    if (BOMBS > 11u) { w.bombs[11] = plan.bombs[11]; }
    if (BOMBS > 12u) { w.bombs[12] = plan.bombs[12]; }
    if (BOMBS > 13u) { w.bombs[13] = plan.bombs[13]; }
    if (BOMBS > 14u) { w.bombs[14] = plan.bombs[14]; }
    if (BOMBS > 15u) { w.bombs[15] = plan.bombs[15]; }
    return w;
}
