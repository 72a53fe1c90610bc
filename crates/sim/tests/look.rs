//! The source's look through loading and subdivision: texture coordinates and normals of
//! each fragment corner come from the same barycentric weights as its position (docs/model.md §1),
//! materials follow their triangles, and a missing texture is a warning that names it.
#![allow(clippy::unwrap_used, missing_docs)]

use std::path::{Path, PathBuf};

use exploder_sim::mesh::{Material, NO_MATERIAL, Surface};
use exploder_sim::subdivide::{Look, SubdivisionPlan, subdivide, subdivide_look};
use exploder_sim::{LoadedScene, Mesh};
use glam::{Mat3, Vec2, Vec3};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// An affine map of positions: interpolating its values at the corners with the position's
/// weights must give its value at the interpolated position.
fn uv_of(p: Vec3) -> Vec2 {
    Vec2::new(
        0.3 * p.x - 0.7 * p.y + 0.2 * p.z + 0.1,
        0.5 * p.y + 0.25 * p.z - 0.4,
    )
}

const N_MAP: Mat3 = Mat3::from_cols_array(&[0.9, 0.1, -0.2, 0.3, 1.1, 0.05, -0.1, 0.2, 0.8]);

fn normal_of(p: Vec3) -> Vec3 {
    N_MAP * p + Vec3::new(0.5, 0.2, 0.9)
}

fn mesh() -> Mesh {
    let positions = vec![
        Vec3::new(0.1, -0.3, 0.2),
        Vec3::new(1.2, 0.1, -0.4),
        Vec3::new(-0.2, 0.9, 0.5),
        Vec3::new(0.7, 0.8, 1.1),
    ];
    let triangles = vec![[0, 1, 2], [1, 3, 2]];
    let at = |t: &[u32; 3]| t.map(|i| positions[i as usize]);
    let surface = Surface {
        uv: Some(triangles.iter().map(|t| at(t).map(uv_of)).collect()),
        normal: Some(triangles.iter().map(|t| at(t).map(normal_of)).collect()),
        material: Some(vec![1, NO_MATERIAL]),
        materials: vec![
            Material {
                name: "unused".into(),
                base_color_factor: [1.0; 4],
                base_color_texture: None,
            },
            Material {
                name: "red".into(),
                base_color_factor: [1.0, 0.0, 0.0, 1.0],
                base_color_texture: None,
            },
        ],
    };
    Mesh {
        positions,
        triangles,
        surface,
    }
}

#[test]
fn corner_attributes_use_the_weights_of_the_positions() {
    let mesh = mesh();
    for n in [1u32, 2, 3, 5, 8] {
        let frags = subdivide(&mesh, &uniform(&mesh, n));
        let look = subdivide_look(&mesh, &uniform(&mesh, n)).unwrap();
        let (uv, normal) = (look.uv.as_ref().unwrap(), look.normal.as_ref().unwrap());
        assert_eq!(uv.len(), frags.len() * 3, "n={n}");
        assert_eq!(normal.len(), frags.len() * 3, "n={n}");
        for f in 0..frags.len() {
            for (j, p) in frags.rest_vertices(f).into_iter().enumerate() {
                let k = 3 * f + j;
                let want = uv_of(p);
                let got = Vec2::from_array(uv[k]);
                assert!(
                    (got - want).length() < 2e-6,
                    "n={n} corner {k}: {got} vs {want}"
                );
                let want = normal_of(p).normalize();
                let got = Vec3::from_array(normal[k]);
                assert!(
                    (got - want).length() < 2e-6,
                    "n={n} corner {k}: {got} vs {want}"
                );
                assert!((got.length() - 1.0).abs() < 1e-6);
            }
        }
        // Triangle 0 is "red", triangle 1 has none: one run each, n² fragments long.
        let per = (n * n) as usize;
        assert_eq!(look.runs.len(), 2);
        assert_eq!(look.runs[0].fragments, 0..per);
        assert_eq!(look.runs[0].material, Some(1));
        assert_eq!(look.runs[1].fragments, per..2 * per);
        assert_eq!(look.runs[1].material, None);
        assert_eq!(look.material_of(per - 1).unwrap().name, "red");
        assert!(look.material_of(per).is_none());
    }
}

#[test]
fn per_triangle_levels_give_each_triangle_its_own_corners_and_material_run() {
    let mesh = mesh();
    let plan = SubdivisionPlan::per_triangle(vec![3, 2]);
    let frags = subdivide(&mesh, &plan);
    let look = subdivide_look(&mesh, &plan).unwrap();
    let uv = look.uv.as_ref().unwrap();
    assert_eq!(uv.len(), 3 * (9 + 4));
    for f in 0..frags.len() {
        for (j, p) in frags.rest_vertices(f).into_iter().enumerate() {
            let got = Vec2::from_array(uv[3 * f + j]);
            assert!((got - uv_of(p)).length() < 2e-6, "fragment {f}");
        }
    }
    // Triangle 0's nine fragments are "red", triangle 1's four have none.
    assert_eq!(look.runs.len(), 2);
    assert_eq!(look.runs[0].fragments, 0..9);
    assert_eq!(look.runs[1].fragments, 9..13);
    assert_eq!(look.material_of(8).unwrap().name, "red");
    assert!(look.material_of(9).is_none());
}

#[test]
fn a_plain_mesh_has_no_look_and_only_what_the_source_has_is_stored() {
    let mut m = mesh();
    m.surface = Surface::default();
    assert_eq!(subdivide_look(&m, &uniform(&m, 3)), None);
    let mut m = mesh();
    m.surface.normal = None;
    m.surface.material = None;
    let look: Look = subdivide_look(&m, &uniform(&m, 2)).unwrap();
    assert!(look.uv.is_some() && look.normal.is_none() && look.runs.is_empty());
}

#[test]
fn a_zero_source_normal_takes_the_face_normal() {
    let mut m = mesh();
    m.surface.normal = Some(vec![[Vec3::ZERO; 3]; 2]);
    let look = subdivide_look(&m, &uniform(&m, 2)).unwrap();
    let frags = subdivide(&m, &uniform(&m, 2));
    for f in 0..frags.len() {
        let n = Vec3::from_array(look.normal.as_ref().unwrap()[3 * f]);
        assert!((n - frags.normal(f)).length() < 1e-5, "fragment {f}: {n}");
    }
}

#[test]
fn the_textured_sphere_loads_uvs_normals_and_its_checker() {
    let path = repo().join("assets/textured/sphere.obj");
    let (mesh, report) = Mesh::load(&path).unwrap();
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
    let s = &mesh.surface;
    assert_eq!(s.materials.len(), 1);
    let tex = s.materials[0].base_color_texture.as_ref().unwrap();
    assert_eq!((tex.width, tex.height, tex.mime), (512, 256, "image/png"));
    // Top-left texel is the first checker colour (orange), the next check blue.
    assert_eq!(&tex.rgba[..4], &[230, 110, 30, 255]);
    assert_eq!(&tex.rgba[64 * 4..64 * 4 + 4], &[30, 90, 210, 255]);
    let (uv, normal) = (s.uv.as_ref().unwrap(), s.normal.as_ref().unwrap());
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for j in 0..3 {
            let p = mesh.positions[tri[j] as usize];
            // The sphere's normals are its positions; `vt` v is flipped to glTF's `v` down:
            // the north pole (+y) is at v = 0.
            assert!((normal[t][j] - p).length() < 1e-5);
            assert!((uv[t][j].y - p.y.acos() / std::f32::consts::PI).abs() < 1e-4);
        }
    }
    assert!(s.material.as_ref().unwrap().iter().all(|&m| m == 0));
}

#[test]
fn a_missing_texture_is_a_warning_naming_it_and_the_material_keeps_kd() {
    let dir = tempfile::tempdir().unwrap();
    let src = repo().join("assets/textured");
    std::fs::copy(src.join("sphere.obj"), dir.path().join("sphere.obj")).unwrap();
    std::fs::write(
        dir.path().join("sphere.mtl"),
        "newmtl checker\nKd 0.5 0.25 1\nmap_Kd gone.png\n",
    )
    .unwrap();
    let (mesh, report) = Mesh::load(&dir.path().join("sphere.obj")).unwrap();
    assert_eq!(report.warnings.len(), 1, "{:?}", report.warnings);
    let w = &report.warnings[0];
    assert!(w.contains("gone.png") && w.contains("sphere.obj"), "{w}");
    let m = &mesh.surface.materials[0];
    assert_eq!(m.base_color_factor, [0.5, 0.25, 1.0, 1.0]);
    assert!(m.base_color_texture.is_none());

    // A missing .mtl: the mesh loads without materials, with a warning naming it.
    std::fs::remove_file(dir.path().join("sphere.mtl")).unwrap();
    let (mesh, report) = Mesh::load(&dir.path().join("sphere.obj")).unwrap();
    assert!(
        report.warnings[0].contains("sphere.mtl"),
        "{:?}",
        report.warnings
    );
    assert!(mesh.surface.materials.is_empty() && mesh.surface.uv.is_some());

    // A texture outside the model's folder stays an error.
    std::fs::write(
        dir.path().join("sphere.mtl"),
        "newmtl checker\nmap_Kd ../x.png\n",
    )
    .unwrap();
    let e = Mesh::load(&dir.path().join("sphere.obj"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("outside the model's folder") && e.contains("../x.png"),
        "{e}"
    );
}

/// A glTF quad (two triangles) in `dir` with NORMAL, TEXCOORD_0 and a material whose
/// base colour texture is `image` (an external file), under a node that mirrors x.
fn write_gltf(dir: &Path, image: &str) -> PathBuf {
    let pos: [[f32; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let nrm: [[f32; 3]; 4] = [
        [0.0, 0.0, 1.0],
        [0.6, 0.0, 0.8],
        [0.0, 0.6, 0.8],
        [0.0, 0.0, 1.0],
    ];
    let uv: [[f32; 2]; 4] = [[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];
    let idx: [u16; 6] = [0, 1, 2, 0, 2, 3];
    let mut bin = Vec::new();
    pos.iter()
        .flatten()
        .for_each(|f| bin.extend(f.to_le_bytes()));
    nrm.iter()
        .flatten()
        .for_each(|f| bin.extend(f.to_le_bytes()));
    uv.iter()
        .flatten()
        .for_each(|f| bin.extend(f.to_le_bytes()));
    idx.iter().for_each(|i| bin.extend(i.to_le_bytes()));
    std::fs::write(dir.join("quad.bin"), &bin).unwrap();
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
        "nodes":[{{"mesh":0,"scale":[-1,1,1]}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"NORMAL":1,"TEXCOORD_0":2}},"indices":3,"material":0}}]}}],
        "materials":[{{"name":"tinted","pbrMetallicRoughness":{{"baseColorFactor":[0.5,1,1,1],"baseColorTexture":{{"index":0}}}}}}],
        "textures":[{{"source":0}}],"images":[{{"uri":"{image}"}}],
        "buffers":[{{"uri":"quad.bin","byteLength":{len}}}],
        "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":48}},{{"buffer":0,"byteOffset":48,"byteLength":48}},
                       {{"buffer":0,"byteOffset":96,"byteLength":32}},{{"buffer":0,"byteOffset":128,"byteLength":12}}],
        "accessors":[{{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},
                     {{"bufferView":1,"componentType":5126,"count":4,"type":"VEC3"}},
                     {{"bufferView":2,"componentType":5126,"count":4,"type":"VEC2"}},
                     {{"bufferView":3,"componentType":5123,"count":6,"type":"SCALAR"}}]}}"#,
        len = bin.len()
    );
    let path = dir.join("quad.gltf");
    std::fs::write(&path, json).unwrap();
    path
}

#[test]
fn gltf_texcoords_normals_and_base_colour_load_through_the_node_transform() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        repo().join("assets/textured/checker.png"),
        dir.path().join("c.png"),
    )
    .unwrap();
    let (mesh, report) = Mesh::load(&write_gltf(dir.path(), "c.png")).unwrap();
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
    let s = &mesh.surface;
    let m = &s.materials[0];
    assert_eq!(
        (m.name.as_str(), m.base_color_factor),
        ("tinted", [0.5, 1.0, 1.0, 1.0])
    );
    assert_eq!(m.base_color_texture.as_ref().unwrap().width, 512);
    // The mirror flips the winding: triangle 0 is stored as corners 0, 2, 1, and its
    // attributes follow; normals are mirrored too (inverse transpose).
    assert_eq!(
        s.uv.as_ref().unwrap()[0],
        [
            Vec2::new(0.0, 1.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0)
        ]
    );
    let n = s.normal.as_ref().unwrap()[0];
    assert!((n[2] - Vec3::new(-0.6, 0.0, 0.8)).length() < 1e-6, "{n:?}");
    assert!((n[1] - Vec3::new(0.0, 0.6, 0.8)).length() < 1e-6, "{n:?}");
    assert_eq!(s.material.as_deref(), Some(&[0, 0][..]));

    // A missing image: a warning naming it; the material keeps its factor.
    let (mesh, report) = Mesh::load(&write_gltf(dir.path(), "nowhere.png")).unwrap();
    assert_eq!(report.warnings.len(), 1);
    assert!(
        report.warnings[0].contains("nowhere.png"),
        "{:?}",
        report.warnings
    );
    assert!(mesh.surface.materials[0].base_color_texture.is_none());
    // Not an image at all: a warning too.
    let (_, report) = Mesh::load(&write_gltf(dir.path(), "quad.bin")).unwrap();
    assert!(
        report.warnings[0].contains("not a PNG or JPEG"),
        "{:?}",
        report.warnings
    );
}

#[test]
fn the_textured_scene_builds_a_look_for_every_fragment() {
    let loaded = LoadedScene::load(&repo().join("assets/scenes/textured.toml")).unwrap();
    let built = loaded.build().unwrap();
    let look = built.look.unwrap();
    let fragments = built.simulation.fragments.len();
    assert_eq!(look.uv.as_ref().unwrap().len(), 3 * fragments);
    assert_eq!(look.normal.as_ref().unwrap().len(), 3 * fragments);
    assert_eq!(look.runs.len(), 1);
    assert_eq!(look.runs[0].fragments, 0..fragments);
    // The bunny has none of it: no look, nothing stored.
    let plain = LoadedScene::load(&repo().join("assets/scenes/two_bombs.toml")).unwrap();
    assert!(plain.build().unwrap().look.is_none());
}

/// Every triangle of `mesh` at level `n`.
fn uniform(mesh: &Mesh, n: u32) -> SubdivisionPlan {
    SubdivisionPlan::uniform(mesh.triangles.len(), n)
}
