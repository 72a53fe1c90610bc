//! Collider shapes made in code: the icosphere (a ball's twin in the tests) and a rock
//! (a noise-displaced icosphere, `assets/meshes/rock.obj`), both closed and
//! outward-wound.

use std::collections::HashMap;

use glam::Vec3;

/// The unit icosphere: an icosahedron whose faces are split in four `level` times and
/// pushed onto the sphere (`20·4^level` triangles, outward-wound). Vertices and
/// triangles as an indexed mesh.
pub fn icosphere_indexed(level: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut v: Vec<Vec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
    let mut f: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..level {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut midpoint = |a: u32, b: u32, v: &mut Vec<Vec3>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                v.push(((v[a as usize] + v[b as usize]) * 0.5).normalize());
                (v.len() - 1) as u32
            })
        };
        let mut next = Vec::with_capacity(f.len() * 4);
        for [a, b, c] in f {
            let ab = midpoint(a, b, &mut v);
            let bc = midpoint(b, c, &mut v);
            let ca = midpoint(c, a, &mut v);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = next;
    }
    (v, f)
}

/// [`icosphere_indexed`] of radius `radius` as triangles.
pub fn icosphere(level: u32, radius: f32) -> Vec<[Vec3; 3]> {
    let (v, f) = icosphere_indexed(level);
    f.iter()
        .map(|t| t.map(|i| v[i as usize] * radius))
        .collect()
}

/// A rock: the icosphere of `level` with each vertex moved along its direction by a
/// smooth noise of relative amplitude `roughness` (a sum of a few random cosine waves
/// seeded by `seed`), then squashed a little so it is not round. Indexed, outward-wound.
pub fn rock_indexed(level: u32, seed: u64, roughness: f32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let (mut v, f) = icosphere_indexed(level);
    let mut s = seed;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 40) as f32) / (1u64 << 24) as f32
    };
    let waves: Vec<(Vec3, f32, f32)> = (0..12)
        .map(|k| {
            let dir = Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize_or(Vec3::X);
            let freq = 1.5 + k as f32 * 0.6;
            (
                dir * freq,
                rnd() * std::f32::consts::TAU,
                1.0 / (1.0 + k as f32 * 0.5),
            )
        })
        .collect();
    let norm: f32 = waves.iter().map(|w| w.2).sum();
    for p in &mut v {
        let n: f32 = waves
            .iter()
            .map(|(k, ph, a)| a * (k.dot(*p) + ph).cos())
            .sum();
        *p *= 1.0 + roughness * n / norm;
        *p *= Vec3::new(1.15, 0.85, 1.0);
    }
    (v, f)
}
