//! docs/model.md §3 oracles on the GPU, to float rounding (the CPU versions are in
//! crates/sim/tests/physics.rs): fade (RK4 integrates the cubic exactly), front (nothing
//! moves before `D/p`), sum (two identical bombs push twice as hard).
#![allow(clippy::unwrap_used, missing_docs)]

use exploder_gpu::{GpuSimulation, probe_acceleration};
use exploder_sim::forces::fragment_acceleration;
use exploder_sim::synthetic::{
    ORACLE_FADE_RATES, ORACLE_FRONT_EXPANSION, oracle_bomb, oracle_fade_exact,
    oracle_fade_tolerance, oracle_fragment, oracle_simulation, oracle_sum_bomb,
    oracle_sum_fragment,
};
use exploder_tests::gpu::gpu;
use glam::Vec3;

fn gpu_xu(g: &GpuSimulation) -> (Vec3, Vec3) {
    let s = g.download_state().unwrap();
    let x = Vec3::new(s[0].x[0][0], s[0].x[1][0], s[0].x[2][0]);
    let u = Vec3::new(s[0].u[0][0], s[0].u[1][0], s[0].u[2][0]);
    (x, u)
}

#[test]
fn fade_oracle_is_integrated_exactly_on_gpu() {
    let Some(ctx) = gpu() else { return };
    for steps_per_second in ORACLE_FADE_RATES {
        let h = 1.0 / steps_per_second as f32;
        let sim = oracle_simulation(vec![oracle_bomb(f32::INFINITY)], h);
        let mut g = GpuSimulation::new(&ctx, &sim).unwrap();
        // Checked every 4 steps (and at ε) to keep readbacks few.
        let mut s = 0;
        while s < 2 * steps_per_second {
            let n = 4.min(2 * steps_per_second - s);
            g.run_steps(n).unwrap();
            s += n;
            let t = s as f64 / steps_per_second as f64;
            let (x_exact, u_exact) = oracle_fade_exact(t);
            let (x, u) = gpu_xu(&g);
            let tol = oracle_fade_tolerance(s);
            assert!(
                (x.x as f64 - x_exact).abs() < tol,
                "h={h} t={t}: x={x} want {x_exact}"
            );
            assert!(
                (u.x as f64 - u_exact).abs() < tol,
                "h={h} t={t}: u={u} want {u_exact}"
            );
            assert!(x.y.abs() < 1e-6 && x.z.abs() < 1e-6, "symmetry: {x}");
        }
        assert_eq!(g.time(), (2 * steps_per_second) as f32 * h);
    }
}

#[test]
fn fade_oracle_acceleration_magnitude_on_gpu() {
    let Some(ctx) = gpu() else { return };
    let bomb = oracle_bomb(f32::INFINITY);
    let frag = [(oracle_fragment(1.0), Vec3::ZERO)];
    for t in [0.0f32, 0.25, 0.5, 0.999] {
        let a = probe_acceleration(&ctx, &[bomb], t, &frag).unwrap()[0];
        assert!(
            (a.length() - (1.0 - t)).abs() < 1e-6,
            "t={t}: |A|={}",
            a.length()
        );
        assert!(a.y.abs() < 1e-7 && a.z.abs() < 1e-7, "t={t}: {a}");
    }
    for t in [1.0f32, 1.5, -0.1] {
        assert_eq!(
            probe_acceleration(&ctx, &[bomb], t, &frag).unwrap()[0],
            Vec3::ZERO,
            "t={t}"
        );
    }
}

#[test]
fn front_oracle_nothing_moves_before_d_over_p_on_gpu() {
    let Some(ctx) = gpu() else { return };
    let p = ORACLE_FRONT_EXPANSION; // the front reaches D = 1 at t = 0.5
    let h = 1.0 / 240.0;
    let sim = oracle_simulation(vec![oracle_bomb(p)], h);
    let mut g = GpuSimulation::new(&ctx, &sim).unwrap();
    // 119 steps end at t = 119/240 < 0.5 - h/2: the front is still short of every vertex.
    g.run_steps(119).unwrap();
    let (x, u) = gpu_xu(&g);
    assert_eq!(
        (x, u),
        (Vec3::ZERO, Vec3::ZERO),
        "moved before the front at t={}",
        g.time()
    );
    g.run_steps(3).unwrap();
    let (_, u) = gpu_xu(&g);
    assert!(
        u.x > 0.0,
        "moves once the front has passed (t={}, u={u})",
        g.time()
    );
    // Directly: no push just before D/p, a push just after.
    let frag = [(oracle_fragment(1.0), Vec3::ZERO)];
    assert_eq!(
        probe_acceleration(&ctx, &[oracle_bomb(p)], 0.49, &frag).unwrap()[0],
        Vec3::ZERO
    );
    assert!(probe_acceleration(&ctx, &[oracle_bomb(p)], 0.51, &frag).unwrap()[0].x > 0.0);
}

#[test]
fn sum_oracle_two_bombs_twice_one_on_gpu() {
    let Some(ctx) = gpu() else { return };
    let b = oracle_sum_bomb();
    let tri = oracle_sum_fragment();
    let frag = [(tri, Vec3::ZERO), (tri, Vec3::new(0.01, -0.02, 0.03))];
    for t in [0.1f32, 0.2, 0.3] {
        let one = probe_acceleration(&ctx, &[b], t, &frag).unwrap();
        let two = probe_acceleration(&ctx, &[b, b], t, &frag).unwrap();
        for (k, (o, w)) in one.iter().zip(&two).enumerate() {
            assert_ne!(*o, Vec3::ZERO);
            // Bombs are summed per vertex first, so doubling commutes with rounding:
            // exactly twice, unless the driver fuses `acc + diff * w` into an FMA.
            assert_eq!(*w, *o * 2.0, "t={t} fragment {k}: two bombs vs twice one");
            // And the GPU evaluates the CPU reference's formula, to rounding.
            let cpu = fragment_acceleration(&[b], t, &tri, frag[k].1);
            let tol = 8.0 * f32::EPSILON * o.length();
            assert!(
                (*o - cpu).length() <= tol,
                "t={t} fragment {k}: GPU {o}, CPU {cpu}"
            );
        }
    }
}
