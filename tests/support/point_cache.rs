//! The point cache tests' fixtures: a small textured grid scene and readers of PC2, MDD
//! and OBJ vertices written from the layouts Blender's Mesh Cache modifier reads
//! (`MOD_meshcache_pc2.cc`, `MOD_meshcache_mdd.cc`), not from the writer's code.

use std::path::Path;

use crate::gpu::repo_root;

/// Grid cells per side: 2 triangles each.
pub const CELLS: usize = 10;
/// Fragments of the grid scene.
pub const FRAGMENTS: usize = 2 * CELLS * CELLS;

/// A small rigid scene in `dir`: a wavy 10 × 10 grid (200 fragments) with texture
/// coordinates and normals, its first 50 triangles without a material, the next 100 in
/// a checker-textured one and the last 50 in a plain red one; one bomb, rotation,
/// gravity, a ground, and a drawn thickness that the cache must leave out.
pub fn grid_scene(dir: &Path) -> String {
    let mut obj = String::from("mtllib grid.mtl\n");
    for r in 0..=CELLS {
        for c in 0..=CELLS {
            let (x, y) = (c as f32 / CELLS as f32, r as f32 / CELLS as f32);
            let z = 0.1 * (6.0 * x).sin() * (4.0 * y).cos();
            obj += &format!("v {} {} {z}\nvt {x} {y}\nvn 0 0 1\n", x - 0.5, y - 0.5);
        }
    }
    let at = |r: usize, c: usize| r * (CELLS + 1) + c + 1;
    let mut tri = 0;
    for r in 0..CELLS {
        for c in 0..CELLS {
            let quad = [
                [at(r, c), at(r, c + 1), at(r + 1, c + 1)],
                [at(r, c), at(r + 1, c + 1), at(r + 1, c)],
            ];
            for t in quad {
                match tri {
                    50 => obj += "usemtl checker\n",
                    150 => obj += "usemtl plain\n",
                    _ => {}
                }
                obj += &format!("f {0}/{0}/{0} {1}/{1}/{1} {2}/{2}/{2}\n", t[0], t[1], t[2]);
                tri += 1;
            }
        }
    }
    std::fs::write(dir.join("grid.obj"), obj).expect("the grid OBJ is written");
    std::fs::write(
        dir.join("grid.mtl"),
        "newmtl checker\nKd 1 1 1\nmap_Kd checker.png\n\nnewmtl plain\nKd 0.8 0.1 0.1\n",
    )
    .expect("the MTL is written");
    std::fs::copy(
        repo_root().join("assets/textured/checker.png"),
        dir.join("checker.png"),
    )
    .expect("the texture is copied");
    let scene = dir.join("grid.toml");
    std::fs::write(
        &scene,
        "[mesh]\npath = \"grid.obj\"\nsubdivision = 1\n\n[simulation]\nfps = 60.0\n\
         substeps = 4\nduration = 1.0\n\n[[bomb]]\nposition = [0.1, 0.0, -0.2]\n\
         start = 0.02\nduration = 0.2\na = 0.01\nb = 0.0\nc = 0.01\nexpansion = 6.0\n\n\
         [physics]\nrotation = true\nmass = \"area\"\ngravity = [0.0, -9.81, 0.0]\n\n\
         [ground]\nheight = -0.6\n\n[render]\nthickness = 0.02\n",
    )
    .expect("the scene is written");
    scene.display().to_string()
}

/// The `v` lines of an OBJ file, in order.
pub fn obj_vertices(path: &Path) -> Vec<[f32; 3]> {
    let text = std::fs::read_to_string(path).expect("the OBJ reads");
    text.lines()
        .filter_map(|l| l.strip_prefix("v "))
        .map(|l| {
            let v: Vec<f32> = l
                .split_whitespace()
                .map(|x| x.parse().expect("a float"))
                .collect();
            [v[0], v[1], v[2]]
        })
        .collect()
}

fn i32_le(b: &[u8], at: usize) -> i32 {
    i32::from_le_bytes(b[at..at + 4].try_into().expect("4 bytes"))
}
fn f32_le(b: &[u8], at: usize) -> f32 {
    f32::from_le_bytes(b[at..at + 4].try_into().expect("4 bytes"))
}
fn i32_be(b: &[u8], at: usize) -> i32 {
    i32::from_be_bytes(b[at..at + 4].try_into().expect("4 bytes"))
}
fn f32_be(b: &[u8], at: usize) -> f32 {
    f32::from_be_bytes(b[at..at + 4].try_into().expect("4 bytes"))
}

/// A PC2 file as its reader sees it.
pub struct Pc2 {
    /// The point count.
    pub points: usize,
    /// The start frame.
    pub start: f32,
    /// The sample rate.
    pub rate: f32,
    /// The sample count.
    pub samples: usize,
    /// Every sample's points, as stored.
    pub data: Vec<u8>,
}

/// Reads a PC2 file, checking the magic, the version and that it holds exactly one
/// block per sample.
pub fn read_pc2(path: &Path) -> Pc2 {
    let b = std::fs::read(path).expect("the PC2 reads");
    assert!(b.len() >= 32, "{} bytes", b.len());
    assert_eq!(&b[..12], b"POINTCACHE2\0");
    assert_eq!(i32_le(&b, 12), 1, "version");
    let pc2 = Pc2 {
        points: i32_le(&b, 16) as usize,
        start: f32_le(&b, 20),
        rate: f32_le(&b, 24),
        samples: i32_le(&b, 28) as usize,
        data: b[32..].to_vec(),
    };
    assert_eq!(
        pc2.data.len(),
        12 * pc2.points * pc2.samples,
        "one block per sample"
    );
    pc2
}

impl Pc2 {
    /// The points of sample `s`.
    pub fn sample(&self, s: usize) -> Vec<[f32; 3]> {
        let at = 12 * self.points * s;
        (0..self.points)
            .map(|p| [0, 1, 2].map(|c| f32_le(&self.data, at + 12 * p + 4 * c)))
            .collect()
    }
}

/// An MDD file as its reader sees it.
pub struct Mdd {
    /// The point count.
    pub points: usize,
    /// Every frame's time in seconds.
    pub times: Vec<f32>,
    /// Every frame's points, as stored.
    pub data: Vec<u8>,
}

/// Reads an MDD file, checking that it holds exactly one block per frame.
pub fn read_mdd(path: &Path) -> Mdd {
    let b = std::fs::read(path).expect("the MDD reads");
    let frames = i32_be(&b, 0) as usize;
    let points = i32_be(&b, 4) as usize;
    let times = (0..frames).map(|k| f32_be(&b, 8 + 4 * k)).collect();
    let data = b[8 + 4 * frames..].to_vec();
    assert_eq!(
        data.len(),
        12 * points * frames,
        "exactly one block per frame"
    );
    Mdd {
        points,
        times,
        data,
    }
}

impl Mdd {
    /// The points of frame `k`.
    pub fn frame(&self, k: usize) -> Vec<[f32; 3]> {
        let at = 12 * self.points * k;
        (0..self.points)
            .map(|p| [0, 1, 2].map(|c| f32_be(&self.data, at + 12 * p + 4 * c)))
            .collect()
    }
}
