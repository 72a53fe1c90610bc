//! Mesh loaders (docs/model.md §1): OBJ through `tobj`, glTF/GLB through `gltf`, validation and
//! normalisation, against hand-made fixtures in `tests/fixtures/`.
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use exploder_sim::{LoadReport, Mesh, SimError};
use glam::Vec3;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

fn load(name: &str) -> (Mesh, LoadReport) {
    let path = fixture(name);
    Mesh::load(&path).unwrap_or_else(|e| panic!("{name} should load: {e}"))
}

/// Loads a file that must fail; returns the error's Display after checking that it names
/// the file and contains every one of `needles`.
fn load_err(path: &Path, needles: &[&str]) -> String {
    let err = match Mesh::load(path) {
        Ok((mesh, _)) => panic!("{} should not load, got {mesh:?}", path.display()),
        Err(e) => e,
    };
    let msg = err.to_string();
    assert!(
        msg.contains(&path.display().to_string()),
        "error does not name the file: {msg}"
    );
    for n in needles {
        assert!(msg.contains(n), "error {msg:?} does not contain {n:?}");
    }
    msg
}

fn corners(mesh: &Mesh, t: usize) -> [Vec3; 3] {
    mesh.triangles[t].map(|i| mesh.positions[i as usize])
}

fn area(mesh: &Mesh, t: usize) -> f32 {
    let [a, b, c] = corners(mesh, t);
    0.5 * (b - a).cross(c - a).length()
}

fn normal(mesh: &Mesh, t: usize) -> Vec3 {
    let [a, b, c] = corners(mesh, t);
    (b - a).cross(c - a).normalize()
}

fn assert_close(a: Vec3, b: Vec3, tol: f32) {
    assert!(
        (a - b).abs().max_element() <= tol,
        "{a} != {b} (tolerance {tol})"
    );
}

/// Writes `contents` to `name` in a fresh temporary directory.
fn temp_file(dir: &tempfile::TempDir, name: &str, contents: &[u8]) -> PathBuf {
    let path = dir.path().join(name);
    std::fs::write(&path, contents).unwrap();
    path
}

// ---------------------------------------------------------------------------------------
// OBJ

#[test]
fn obj_quad_and_pentagon_are_triangulated() {
    let (mesh, report) = load("quads_pentagon.obj");
    assert_eq!(mesh.triangles.len(), 5, "quad -> 2, pentagon -> 3");
    assert_eq!(report.triangles, 5);
    assert_eq!(report.degenerate_dropped, 0);
    assert_eq!(report.objects, 1);

    // The quad lies in z = 0 (area 2), the pentagon in z = 1 (area 5).
    let (mut quad, mut penta, mut nq, mut np) = (0.0, 0.0, 0, 0);
    for t in 0..mesh.triangles.len() {
        let z = corners(&mesh, t)[0].z;
        assert!(
            corners(&mesh, t).iter().all(|p| p.z == z),
            "triangle {t} not planar in z"
        );
        if z == 0.0 {
            quad += area(&mesh, t);
            nq += 1;
        } else {
            penta += area(&mesh, t);
            np += 1;
        }
        // Winding kept: counter-clockwise seen from +z.
        assert_close(normal(&mesh, t), Vec3::Z, 1e-6);
    }
    assert_eq!((nq, np), (2, 3));
    assert!((quad - 2.0f32).abs() < 1e-6, "quad area {quad}");
    assert!((penta - 5.0f32).abs() < 1e-6, "pentagon area {penta}");
    assert_eq!(
        report.bounds,
        (Vec3::new(-1.0, 0.0, 0.0), Vec3::new(3.0, 2.0, 1.0))
    );
}

#[test]
fn obj_every_object_is_used() {
    let (mesh, report) = load("two_objects.obj");
    assert_eq!(mesh.triangles.len(), 2);
    assert_eq!(report.objects, 2);
    let mut zs: Vec<f32> = (0..2).map(|t| corners(&mesh, t)[0].z).collect();
    zs.sort_by(f32::total_cmp);
    assert_eq!(zs, vec![0.0, 2.0]);
    // Relative indices (f -3 -2 -1) of the second object resolve to its own vertices.
    let second = (0..2).find(|&t| corners(&mesh, t)[0].z == 2.0).unwrap();
    assert_eq!(
        corners(&mesh, second),
        [
            Vec3::new(0.0, 0.0, 2.0),
            Vec3::new(1.0, 0.0, 2.0),
            Vec3::new(0.0, 1.0, 2.0)
        ]
    );
}

#[test]
fn obj_degenerate_triangle_is_dropped_and_counted() {
    let (mesh, report) = load("degenerate.obj");
    assert_eq!(mesh.triangles.len(), 1);
    assert_eq!(report.triangles, 1);
    assert_eq!(report.degenerate_dropped, 1);
    assert!((area(&mesh, 0) - 0.5).abs() < 1e-7);
}

#[test]
fn obj_truncated_vertex_is_an_error() {
    load_err(
        &fixture("truncated.obj"),
        &["line 3", "vertex 3", "2 numbers"],
    );
}

#[test]
fn obj_out_of_range_index_is_an_error() {
    load_err(
        &fixture("out_of_range.obj"),
        &[
            "line 6",
            "face refers to vertex 9 but the file has 4 vertices",
        ],
    );
}

#[test]
fn obj_nan_vertex_is_an_error() {
    load_err(
        &fixture("nan_vertex.obj"),
        &["line 2", "vertex 2", "non-finite", "NaN"],
    );
}

#[test]
fn obj_missing_file_is_an_io_error() {
    let path = fixture("does_not_exist.obj");
    let err = Mesh::load(&path).unwrap_err();
    assert!(matches!(err, SimError::Io { .. }), "{err:?}");
    assert!(err.to_string().contains("does_not_exist.obj"), "{err}");
}

#[test]
fn obj_more_malformed_inputs_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
    let cases: &[(&str, String, &[&str])] = &[
        (
            "two_index_face.obj",
            format!("{tri}f 1 2\n"),
            &["line 4", "face has 2 vertex"],
        ),
        (
            "garbage_coord.obj",
            format!("v 0 zero 0\n{tri}f 1 2 3\n"),
            &["line 1", "\"zero\"", "not a number"],
        ),
        (
            "garbage_index.obj",
            format!("{tri}f 1 two 3\n"),
            &["line 4", "\"two\" is not an index"],
        ),
        (
            "garbage_line.obj",
            format!("{tri}hello world\nf 1 2 3\n"),
            &["line 4", "unknown statement \"hello\""],
        ),
        (
            "zero_index.obj",
            format!("{tri}f 0 1 2\n"),
            &["line 4", "vertex 0", "start at 1"],
        ),
        (
            "relative_far.obj",
            format!("{tri}f -1 -2 -4\n"),
            &["line 4", "vertex -4", "only 3 vertices precede"],
        ),
        (
            "texcoord_far.obj",
            format!("{tri}vt 0 0\nf 1/1 2/1 3/-9\n"),
            &["line 5", "texture coordinate"],
        ),
        (
            "normal_far.obj",
            format!("{tri}vn 0 0 1\nf 1//1 2//1 3//7\n"),
            &["line 5", "normal 7 but the file has 1 normals"],
        ),
        (
            "zero_w.obj",
            format!("v 0 0 0 0\n{tri}f 2 3 4\n"),
            &["line 1", "w = 0"],
        ),
        (
            "five_numbers.obj",
            format!("v 0 0 0 1 1\n{tri}f 2 3 4\n"),
            &["line 1", "5 numbers"],
        ),
        (
            "inf_vertex.obj",
            format!("v inf 0 0\n{tri}f 2 3 4\n"),
            &["line 1", "non-finite"],
        ),
        (
            "no_faces.obj",
            tri.to_string(),
            &["no non-degenerate triangles"],
        ),
        ("empty.obj", String::new(), &["no non-degenerate triangles"]),
    ];
    for (name, text, needles) in cases {
        let path = temp_file(&dir, name, text.as_bytes());
        load_err(&path, needles);
    }
    let binary = temp_file(&dir, "binary.obj", &[0x76, 0x20, 0xff, 0xfe, 0x00, 0x01]);
    load_err(&binary, &["UTF-8"]);
}

#[test]
fn obj_accepts_common_variants() {
    let dir = tempfile::tempdir().unwrap();
    // Forward references, w weights, vertex colours, texture/normal indices, CRLF, comments,
    // smoothing groups, materials and polylines (skipped) all load.
    let text = "# comment\r\n#another\r\nmtllib missing.mtl\r\no thing\r\ns 1\r\nusemtl red\r\n\
                f 1/1/1 2/2/1 3/3/1\r\nv 0 0 0 1\r\nv 2 0 0 2\r\nv 0 1 0 1 0.5 0.5\r\n\
                vt 0 0\r\nvt 1\r\nvt 0 1 0\r\nvn 0 0 1\r\nl 1 2\r\ng group\r\nf 1 2 3\r\n";
    let path = temp_file(&dir, "variants.obj", text.as_bytes());
    let (mesh, report) = Mesh::load(&path).unwrap();
    assert_eq!(report.triangles, 2);
    assert_eq!(report.objects, 2);
    assert_eq!(
        corners(&mesh, 0),
        [
            Vec3::ZERO,
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0)
        ]
    );
}

#[test]
fn normalize_centres_bounds_and_gives_unit_radius() {
    for name in ["quads_pentagon.obj", "parent_child.gltf", "triangle.glb"] {
        let (mut mesh, _) = load(name);
        mesh.normalize();
        let (lo, hi) = mesh.bounds();
        assert_close((lo + hi) * 0.5, Vec3::ZERO, 1e-6);
        let r = mesh.bounding_radius();
        assert!((r - 1.0).abs() < 1e-6, "{name}: radius {r}");
    }
}

#[test]
fn bunny_loads_with_all_its_triangles() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/bunny.obj");
    let (mesh, report) = Mesh::load(&path).unwrap();
    assert_eq!(report.triangles + report.degenerate_dropped, 3674);
    assert_eq!(report.triangles, 3674);
    assert_eq!(mesh.triangles.len(), 3674);
    assert_eq!(report.objects, 1);
}

// ---------------------------------------------------------------------------------------
// glTF / GLB

#[test]
fn gltf_node_transforms_are_applied() {
    let (mesh, report) = load("parent_child.gltf");
    assert_eq!(report.triangles, 1);
    assert_eq!(report.objects, 1);
    // Local (0,0,0), (1,0,0), (0,1,0); child: scale (2,3,4) then translate (0,5,0);
    // parent matrix: rotate 90° about +z ((x,y) -> (-y,x)) then translate (10,0,0).
    //   (0,0,0) -> (0,5,0) -> (-5,0,0) -> (5,0,0)
    //   (1,0,0) -> (2,5,0) -> (-5,2,0) -> (5,2,0)
    //   (0,1,0) -> (0,8,0) -> (-8,0,0) -> (2,0,0)
    let expected = [
        Vec3::new(5.0, 0.0, 0.0),
        Vec3::new(5.0, 2.0, 0.0),
        Vec3::new(2.0, 0.0, 0.0),
    ];
    for (got, want) in corners(&mesh, 0).into_iter().zip(expected) {
        assert_close(got, want, 1e-6);
    }
    assert_close(normal(&mesh, 0), Vec3::Z, 1e-6);
}

#[test]
fn gltf_mirroring_transform_keeps_the_front() {
    let text = std::fs::read_to_string(fixture("parent_child.gltf")).unwrap();
    let mirrored = text.replace("\"scale\": [2, 3, 4]", "\"scale\": [-2, 3, 4]");
    assert_ne!(text, mirrored);
    let dir = tempfile::tempdir().unwrap();
    let path = temp_file(&dir, "mirrored.gltf", mirrored.as_bytes());
    let (mesh, _) = Mesh::load(&path).unwrap();
    // Mirrored in x before the rotation: (0,5,0), (-2,5,0), (0,8,0) -> rotate, translate.
    let mut got = corners(&mesh, 0).to_vec();
    got.sort_by(|a, b| a.y.total_cmp(&b.y).then(a.x.total_cmp(&b.x)));
    let want = [
        Vec3::new(5.0, -2.0, 0.0),
        Vec3::new(2.0, 0.0, 0.0),
        Vec3::new(5.0, 0.0, 0.0),
    ];
    for (g, w) in got.into_iter().zip(want) {
        assert_close(g, w, 1e-6);
    }
    // A mirror would turn the triangle's winding around; the loader flips it back so that
    // the front (+z, the transformed normal) stays the front.
    assert_close(normal(&mesh, 0), Vec3::Z, 1e-6);
}

#[test]
fn glb_loads() {
    let (mesh, report) = load("triangle.glb");
    assert_eq!(report.triangles, 2);
    assert_eq!(report.objects, 1);
    assert_eq!(report.bounds, (Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0)));
    let total: f32 = (0..2).map(|t| area(&mesh, t)).sum();
    assert!((total - 1.0).abs() < 1e-6);
}

#[test]
fn gltf_lines_are_rejected_naming_the_mode() {
    load_err(
        &fixture("lines.gltf"),
        &["mesh 'wire' primitive 0", "mode Lines", "only triangles"],
    );
}

#[test]
fn glb_truncated_is_an_error() {
    load_err(
        &fixture("truncated.glb"),
        &["truncated GLB", "500 bytes", "40"],
    );
}

#[test]
fn gltf_missing_file_is_an_io_error() {
    let err = Mesh::load(&fixture("does_not_exist.glb")).unwrap_err();
    assert!(matches!(err, SimError::Io { .. }), "{err:?}");
}

#[test]
fn gltf_broken_documents_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let good = std::fs::read_to_string(fixture("parent_child.gltf")).unwrap();
    let glb = std::fs::read(fixture("triangle.glb")).unwrap();
    let cases: Vec<(&str, Vec<u8>, Vec<&str>)> = vec![
        ("not_json.gltf", b"{ this is not json".to_vec(), vec!["invalid glTF"]),
        (
            "bad_accessor.gltf",
            good.replace("\"POSITION\": 0", "\"POSITION\": 7").into_bytes(),
            vec!["POSITION", "accessor 7"],
        ),
        (
            "bad_index.gltf",
            good.replace("AAABAAIA\"", "AAABAAkA\"").into_bytes(),
            vec!["mesh 'tri' primitive 0", "vertex 9", "3 vertices"],
        ),
        (
            "short_view.gltf",
            good.replace("\"byteLength\": 36", "\"byteLength\": 30").into_bytes(),
            vec!["POSITION accessor 0", "do not fit"],
        ),
        (
            "float_indices.gltf",
            good.replace("\"componentType\": 5123", "\"componentType\": 5126").into_bytes(),
            vec!["index accessor 1", "unsigned"],
        ),
        (
            "bad_stride.gltf",
            good.replace("\"target\": 34962", "\"target\": 34962, \"byteStride\": 4").into_bytes(),
            vec!["stride 4"],
        ),
        (
            "external.gltf",
            good.replace(
                "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIA",
                "missing.bin",
            )
            .into_bytes(),
            vec!["buffer 0", "missing.bin"],
        ),
        (
            "bad_uri.gltf",
            good.replace(
                "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIA",
                "%FF.bin",
            )
            .into_bytes(),
            vec!["buffer 0", "UTF-8"],
        ),
        (
            "cycle.gltf",
            good.replace("\"mesh\": 0\n", "\"mesh\": 0, \"children\": [0]\n").into_bytes(),
            vec!["cycle"],
        ),
        ("tiny.glb", b"glTF\x02\0".to_vec(), vec!["truncated GLB"]),
        ("short_header.glb", [&b"glTF\x02\0\0\0\x04\0\0\0"[..], &glb[12..]].concat(), vec!["invalid GLB"]),
        ("version1.glb", [&b"glTF\x01\0\0\0"[..], &glb[8..]].concat(), vec!["version 1"]),
        ("no_bin.glb", glb[..glb.len() - 80].to_vec(), vec!["truncated GLB"]),
    ];
    for (name, bytes, needles) in cases {
        let path = temp_file(&dir, name, &bytes);
        load_err(&path, &needles);
    }
}

#[test]
fn gltf_external_buffer_loads() {
    // The same triangle with its buffer in a separate .bin file next to the .gltf.
    let dir = tempfile::tempdir().unwrap();
    let mut bin = Vec::new();
    for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        bin.extend_from_slice(&v.to_le_bytes());
    }
    for i in [0u16, 1, 2] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    temp_file(&dir, "tri data.bin", &bin);
    let good = std::fs::read_to_string(fixture("parent_child.gltf")).unwrap();
    let text = good.replace(
        "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAAAAABAAIA",
        "tri%20data.bin",
    );
    let path = temp_file(&dir, "external.gltf", text.as_bytes());
    let (mesh, report) = Mesh::load(&path).unwrap();
    assert_eq!(report.triangles, 1);
    assert_close(
        mesh.positions[mesh.triangles[0][1] as usize],
        Vec3::new(5.0, 2.0, 0.0),
        1e-6,
    );
}
