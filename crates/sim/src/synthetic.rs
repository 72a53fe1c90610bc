//! Synthetic scenes: for benchmarks, `n` small fragments scattered in the unit ball and
//! `b` bombs that are active (and reach everywhere) for the whole run, so every
//! fragment-step does the full work; and the one-fragment scenes of docs/model.md §3's oracles,
//! shared by the CPU and GPU oracle tests.

use glam::Vec3;

use crate::bomb::Bomb;
use crate::fragments::Fragments;
use crate::physics::{Ground, Mass, Physics};
use crate::simulation::Simulation;

/// A reproducible pseudo-random number in `[0, 1)` from a 64-bit state (SplitMix64).
fn next(state: &mut u64) -> f32 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
}

/// `fragments` fragments of side about 0.01 in the unit ball, `bombs` bombs spread
/// around the origin, active from `t = 0` for 100 s with `p = +inf`; step 1/240 s.
pub fn bench_simulation(fragments: usize, bombs: usize) -> Simulation {
    let mut s = 0x5EED_u64;
    let mut tris = Vec::with_capacity(fragments);
    for _ in 0..fragments {
        let c = loop {
            let p = Vec3::new(next(&mut s), next(&mut s), next(&mut s)) * 2.0 - Vec3::ONE;
            if p.length_squared() <= 1.0 {
                break p;
            }
        };
        let e1 = Vec3::new(next(&mut s), next(&mut s), next(&mut s)) * 0.01;
        let e2 = Vec3::new(next(&mut s), next(&mut s), next(&mut s)) * 0.01;
        tris.push([c, c + e1, c + e2.cross(e1).normalize_or(Vec3::Y) * 0.01]);
    }
    let bombs = (0..bombs)
        .map(|k| {
            let a = k as f32 * 2.399_963; // golden angle: spread without clustering
            Bomb {
                origin: [0.3 * a.cos(), 0.3 * a.sin(), 0.1 * k as f32 - 0.1],
                start: 0.0,
                duration: 100.0,
                a: 1.0,
                b: 0.1,
                c: 0.05,
                expansion: f32::INFINITY,
            }
        })
        .collect();
    Simulation::new(Fragments::from_triangles(&tris), bombs, None, 1.0 / 240.0)
}

/// The rigid physics `exploder bench --physics rigid` times on [`bench_simulation`]:
/// rotation, mass ∝ area, gravity −9.81 in y, drag and angular drag 0.1 /s and a ground
/// at y = −1 (restitution 0.3, friction 0.5), just below the fragments' unit ball, and
/// the default angular speed cap.
pub fn bench_rigid_physics() -> Physics {
    Physics {
        rotation: true,
        mass: Mass::Area,
        gravity: [0.0, -9.81, 0.0],
        drag: 0.1,
        angular_drag: 0.1,
        ground: Some(Ground {
            height: -1.0,
            restitution: 0.3,
            friction: 0.5,
        }),
        ..Physics::default()
    }
}

/// The small equilateral fragment of the docs/model.md §3 oracles: centred at `(d, 0, 0)`,
/// perpendicular to the x axis, circumradius 1e-4.
pub fn oracle_fragment(d: f32) -> [Vec3; 3] {
    let r = 1e-4f32;
    [90f32, 210.0, 330.0].map(|deg| {
        let a = deg.to_radians();
        Vec3::new(d, r * a.cos(), r * a.sin())
    })
}

/// The oracles' bomb: at the origin, from `t = 0` for 1 s, `a = b = 0`, `c = 1`, with
/// expansion rate `expansion`.
pub fn oracle_bomb(expansion: f32) -> Bomb {
    Bomb {
        origin: [0.0; 3],
        start: 0.0,
        duration: 1.0,
        a: 0.0,
        b: 0.0,
        c: 1.0,
        expansion,
    }
}

/// The oracle fragment at `D = 1` with `bombs`, no ball, step `h`.
pub fn oracle_simulation(bombs: Vec<Bomb>, h: f32) -> Simulation {
    Simulation::new(
        Fragments::from_triangles(&[oracle_fragment(1.0)]),
        bombs,
        None,
        h,
    )
}

/// Steps per second at which the fade oracle is integrated: each divides `ε = 1`.
pub const ORACLE_FADE_RATES: [u64; 3] = [240, 100, 64];

/// The fade oracle's closed form at time `t`: distance gained along +x and speed,
/// `(t²/2 − t³/6, t − t²/2)` while the bomb fades (`t < ε = 1`), then coasting at `ε/2`.
pub fn oracle_fade_exact(t: f64) -> (f64, f64) {
    if t < 1.0 {
        (t * t / 2.0 - t * t * t / 6.0, t - t * t / 2.0)
    } else {
        (1.0 / 3.0 + 0.5 * (t - 1.0), 0.5)
    }
}

/// How far the fade oracle may be from [`oracle_fade_exact`] after `steps` steps: RK4
/// is exact for the cubic, so what is left is f32 rounding, at most about one unit in
/// the last place of the state per step.
pub fn oracle_fade_tolerance(steps: u64) -> f64 {
    1e-6 + steps as f64 * f32::EPSILON as f64
}

/// The front oracle's expansion rate `p`: the front reaches the fragment (`D = 1`) at
/// `t = D/p = 0.5`.
pub const ORACLE_FRONT_EXPANSION: f32 = 2.0;

/// The sum oracle's bomb: any bomb will do; this one has every term of `g_k` and a
/// finite front.
pub fn oracle_sum_bomb() -> Bomb {
    Bomb {
        origin: [0.3, -0.2, 0.1],
        start: 0.0,
        duration: 0.7,
        a: 1.3,
        b: 0.2,
        c: 0.05,
        expansion: 5.0,
    }
}

/// The sum oracle's fragment: a triangle in general position near [`oracle_sum_bomb`].
pub fn oracle_sum_fragment() -> [Vec3; 3] {
    [
        Vec3::new(0.5, 0.1, 0.0),
        Vec3::new(0.6, 0.2, 0.1),
        Vec3::new(0.4, 0.3, -0.1),
    ]
}
