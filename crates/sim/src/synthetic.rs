//! Synthetic scenes: for benchmarks, `n` small fragments scattered in the unit ball and
//! `b` bombs that are active (and reach everywhere) for the whole run, so every
//! fragment-step does the full work; and the one-fragment scenes of SPEC §3's oracles,
//! shared by the CPU and GPU oracle tests.

use glam::Vec3;

use crate::bomb::Bomb;
use crate::fragments::Fragments;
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

/// The small equilateral fragment of the SPEC §3 oracles: centred at `(d, 0, 0)`,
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
