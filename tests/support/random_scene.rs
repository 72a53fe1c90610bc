//! Seeded random scenes for the CPU/GPU parity tests: small meshes built in code,
//! 1–8 bombs with random timing and parameters (some with `p = +inf`), half with a ball.
//!
//! Discrete decisions (the ball's `|Q − C| < R`, a bomb front's `d > δ·p`) flip on
//! rounding near a tie, so fronts are fast and the ball moves a good distance per step:
//! a tie within float rounding then needs a coincidence of about 1e-5 per fragment.

use exploder_sim::fragments::Fragments;
use exploder_sim::subdivide::subdivide_triangle;
use exploder_sim::{Ball, Bomb, Simulation};
use glam::Vec3;

/// A small deterministic generator (no dependency).
pub struct Rng(u64);

impl Rng {
    /// A generator for `seed`.
    pub fn new(seed: u64) -> Self {
        let mut r = Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ 0x5151_5151);
        r.next_u32();
        r
    }

    /// Uniform in [0, 2^32).
    pub fn next_u32(&mut self) -> u32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 32) as u32
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 / (1u32 << 24) as f32
    }

    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in [0, n).
    pub fn below(&mut self, n: u32) -> u32 {
        self.next_u32() % n.max(1)
    }

    /// Uniform in the cube of half-side `s`.
    pub fn cube(&mut self, s: f32) -> Vec3 {
        Vec3::new(self.range(-s, s), self.range(-s, s), self.range(-s, s))
    }

    /// A random unit vector.
    pub fn dir(&mut self) -> Vec3 {
        loop {
            let v = self.cube(1.0);
            let l = v.length();
            if l > 0.1 && l <= 1.0 {
                return v / l;
            }
        }
    }
}

fn jittered_sphere(rng: &mut Rng) -> Vec<[Vec3; 3]> {
    let (lat, lon) = (6 + rng.below(5), 8 + rng.below(8));
    let jitter = rng.range(0.0, 0.08);
    let mut pts = Vec::new();
    for i in 0..=lat {
        for j in 0..lon {
            let th = std::f32::consts::PI * i as f32 / lat as f32;
            let ph = std::f32::consts::TAU * j as f32 / lon as f32;
            let p = Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin());
            pts.push(p * (1.0 + rng.range(-jitter, jitter)));
        }
    }
    let at = |i: u32, j: u32| pts[(i * lon + j % lon) as usize];
    let mut tris = Vec::new();
    for i in 0..lat {
        for j in 0..lon {
            let (a, b, c, d) = (at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1));
            if i > 0 {
                tris.push([a, c, d]);
            }
            if i + 1 < lat {
                tris.push([a, b, c]);
            }
        }
    }
    tris
}

fn soup(rng: &mut Rng) -> Vec<[Vec3; 3]> {
    let n = 150 + rng.below(250);
    (0..n)
        .map(|_| {
            let c = rng.cube(1.0);
            let s = rng.range(0.03, 0.2);
            [c + rng.cube(s), c + rng.cube(s), c + rng.cube(s)]
        })
        .collect()
}

/// The corners `a, b, c, d` of each cell of an `n`×`n` grid over `[-1, 1]²` in `x, z`,
/// lifted to `y = tilt.x·x + tilt.z·z`, row by row: split as `[a, b, c]`, `[a, c, d]`.
pub fn tilted_grid_cells(n: u32, tilt: Vec3) -> Vec<[Vec3; 4]> {
    let p = |a: u32, b: u32| {
        let (x, z) = (
            a as f32 / n as f32 * 2.0 - 1.0,
            b as f32 / n as f32 * 2.0 - 1.0,
        );
        Vec3::new(x, tilt.x * x + tilt.z * z, z)
    };
    let mut cells = Vec::new();
    for i in 0..n {
        for j in 0..n {
            cells.push([p(i, j), p(i + 1, j), p(i + 1, j + 1), p(i, j + 1)]);
        }
    }
    cells
}

fn grid(rng: &mut Rng) -> Vec<[Vec3; 3]> {
    let n = 4 + rng.below(5);
    let level = 1 + rng.below(3);
    let tilt = rng.dir() * 0.3;
    let mut tris = Vec::new();
    for [a, b, c, d] in tilted_grid_cells(n, tilt) {
        subdivide_triangle(&[a, b, c], level, |t| tris.push(t));
        subdivide_triangle(&[a, c, d], level, |t| tris.push(t));
    }
    tris
}

/// Random triangles of one of three kinds: a jittered sphere, a soup of small
/// triangles in a box, or a tilted subdivided grid. None is degenerate.
pub fn random_mesh(rng: &mut Rng) -> Vec<[Vec3; 3]> {
    let tris = match rng.below(3) {
        0 => jittered_sphere(rng),
        1 => soup(rng),
        _ => grid(rng),
    };
    tris.into_iter()
        .filter(|[a, b, c]| (*b - *a).cross(*c - *a).length() > 1e-5)
        .collect()
}

/// A random bomb near the unit sphere; one in four has `p = +inf`.
pub fn random_bomb(rng: &mut Rng) -> Bomb {
    Bomb {
        origin: rng.cube(1.3).to_array(),
        start: rng.range(0.0, 0.6),
        duration: rng.range(0.1, 0.8),
        a: rng.range(0.0, 2.0),
        b: rng.range(0.0, 1.0),
        c: rng.range(0.02, 0.5),
        expansion: if rng.below(4) == 0 {
            f32::INFINITY
        } else {
            (rng.range(2f32.ln(), 60f32.ln())).exp()
        },
    }
}

/// A ball that flies through the middle of the scene.
pub fn random_ball(rng: &mut Rng) -> Ball {
    let dir = rng.dir();
    let speed = rng.range(3.0, 8.0);
    let offset = rng.cube(0.4);
    Ball {
        position: offset - dir * 3.0,
        velocity: dir * speed,
        radius: rng.range(0.15, 0.5),
        start: rng.range(0.0, 0.3),
        k: [0.0, 0.5, 1.0, 2.0][rng.below(4) as usize],
        duration: rng.range(0.1, 0.5),
        abc: [
            rng.range(0.0, 2.0),
            rng.range(0.0, 0.5),
            rng.range(0.02, 0.3),
        ],
        expansion: if rng.below(4) == 0 {
            f32::INFINITY
        } else {
            rng.range(2.0, 40.0)
        },
    }
}

/// Scene `seed`: a random mesh, 1–8 random bombs, a ball for odd seeds, and a step of
/// 1/120 or 1/240 s. Returns the simulation and the number of steps in one second.
pub fn random_scene(seed: u64) -> (Simulation, u64) {
    let mut rng = Rng::new(seed);
    let tris = random_mesh(&mut rng);
    let bombs = (0..1 + rng.below(8))
        .map(|_| random_bomb(&mut rng))
        .collect();
    let ball = (seed % 2 == 1).then(|| random_ball(&mut rng));
    let steps_per_second = [120u64, 240][rng.below(2) as usize];
    let h = 1.0 / steps_per_second as f32;
    (
        Simulation::new(Fragments::from_triangles(&tris), bombs, ball, h),
        steps_per_second,
    )
}
