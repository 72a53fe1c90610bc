// The classical RK4 step of docs/model.md §3, written once for `rk4_step` and `rk4_window`.
// GPU twin of `rk4_fragment` (crates/sim/src/rk4_step.rs).

import package::shared::forces::{Stage, acceleration};
import package::shared::fragments::{Lane, Stepped};

// One step of fragment `f` with step `h`, `hh = h/2`, `h6 = h/6`; `s0`, `sh`, `s1` are
// the bombs at the stage times t0, t0 + h/2 (stages 2 and 3) and t0 + h.
fn rk4_stages(f: Lane, h: f32, hh: f32, h6: f32, s0: Stage, sh: Stage, s1: Stage) -> Stepped {
    let x = f.x;
    let u = f.u;
    let k1x = u;
    let k1u = acceleration(s0, f.r0, f.r1, f.r2, x);
    let k2x = u + k1u * hh;
    let k2u = acceleration(sh, f.r0, f.r1, f.r2, x + k1x * hh);
    let k3x = u + k2u * hh;
    let k3u = acceleration(sh, f.r0, f.r1, f.r2, x + k2x * hh);
    let k4x = u + k3u * h;
    let k4u = acceleration(s1, f.r0, f.r1, f.r2, x + k3x * h);
    return Stepped(
        x + (k1x + k2x * 2.0 + k3x * 2.0 + k4x) * h6,
        u + (k1u + k2u * 2.0 + k3u * 2.0 + k4u) * h6,
    );
}
