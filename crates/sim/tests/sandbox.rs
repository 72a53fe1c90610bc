//! The folder rule and the caps of `mesh::LoadOptions`: what a model may name, which files
//! are read at all, and the limits checked before any work.
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use exploder_sim::mesh::{LoadOptions, lexically_inside, load_gltf_bytes};
use exploder_sim::{LoadedScene, Mesh, SimError};

/// One triangle: 3 float positions and 3 u16 indices.
fn triangle_bin() -> Vec<u8> {
    let mut bin = Vec::new();
    for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        bin.extend_from_slice(&v.to_le_bytes());
    }
    for i in [0u16, 1, 2] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    bin
}

/// A glTF of one triangle whose buffer is `uri`, instanced by `nodes` nodes.
fn gltf(uri: &str, nodes: usize) -> String {
    let node_list: Vec<String> = (0..nodes).map(|i| i.to_string()).collect();
    let node_objs: Vec<&str> = vec![r#"{ "mesh": 0 }"#; nodes];
    format!(
        r#"{{
  "asset": {{ "version": "2.0" }},
  "scenes": [ {{ "nodes": [{}] }} ],
  "nodes": [ {} ],
  "meshes": [ {{ "primitives": [ {{ "attributes": {{ "POSITION": 0 }}, "indices": 1 }} ] }} ],
  "buffers": [ {{ "byteLength": 42, "uri": "{uri}" }} ],
  "bufferViews": [
    {{ "buffer": 0, "byteOffset": 0, "byteLength": 36 }},
    {{ "buffer": 0, "byteOffset": 36, "byteLength": 6 }}
  ],
  "accessors": [
    {{ "bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
      "min": [0, 0, 0], "max": [1, 1, 0] }},
    {{ "bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR" }}
  ]
}}"#,
        node_list.join(", "),
        node_objs.join(", ")
    )
}

fn write(path: &Path, bytes: impl AsRef<[u8]>) -> PathBuf {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).unwrap();
    }
    std::fs::write(path, bytes).unwrap();
    path.to_owned()
}

#[test]
fn lexical_rule() {
    let inside = |p: &str| lexically_inside(Path::new(p)).map(|p| p.display().to_string());
    assert_eq!(inside("a.bin").as_deref(), Some("a.bin"));
    assert_eq!(inside("./a/./b.bin").as_deref(), Some("a/b.bin"));
    assert_eq!(inside("a/../b.bin").as_deref(), Some("b.bin"));
    assert_eq!(inside("a/b/../../c.bin").as_deref(), Some("c.bin"));
    assert_eq!(inside("../a.bin"), None);
    assert_eq!(inside("a/../../a.bin"), None);
    assert_eq!(inside("/etc/passwd"), None);
    // A backslash is part of a file name on Unix, so this names one file inside.
    #[cfg(unix)]
    assert_eq!(inside("..\\a.bin").as_deref(), Some("..\\a.bin"));
}

#[test]
fn in_memory_files_get_the_resolved_relative_path() {
    let asked = std::cell::RefCell::new(Vec::new());
    let files = |p: &Path| {
        asked.borrow_mut().push(p.to_owned());
        Some(triangle_bin())
    };
    let text = gltf("a/./b/..//tri%20data.bin", 1);
    let (_, report) = load_gltf_bytes(text.as_bytes(), &LoadOptions::default(), &files).unwrap();
    assert_eq!(report.triangles, 1);
    assert_eq!(*asked.borrow(), vec![PathBuf::from("a/tri data.bin")]);

    // Outside, allowed: the path as written goes to the reader.
    asked.borrow_mut().clear();
    let allow = LoadOptions {
        allow_outside_paths: true,
        ..LoadOptions::default()
    };
    let text = gltf("file:///data/tri.bin", 1);
    load_gltf_bytes(text.as_bytes(), &allow, &files).unwrap();
    assert_eq!(*asked.borrow(), vec![PathBuf::from("/data/tri.bin")]);
    // Refused, the reader is never asked.
    asked.borrow_mut().clear();
    let err = load_gltf_bytes(text.as_bytes(), &LoadOptions::default(), &files).unwrap_err();
    assert_eq!(
        err.to_string(),
        "<memory>: buffer 0 refers to \"file:///data/tri.bin\" outside the model's folder"
    );
    assert!(asked.borrow().is_empty());
}

#[cfg(unix)]
#[test]
fn a_symbolic_link_out_of_the_folder_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let secret = write(&dir.path().join("secret/tri.bin"), triangle_bin());
    let model = write(&dir.path().join("model/m.gltf"), gltf("link/tri.bin", 1));
    std::os::unix::fs::symlink(secret.parent().unwrap(), dir.path().join("model/link")).unwrap();
    let err = Mesh::load(&model).unwrap_err();
    assert_eq!(
        err.to_string(),
        format!(
            "{}: buffer 0 refers to \"link/tri.bin\" outside the model's folder",
            model.display()
        )
    );
    let allow = LoadOptions {
        allow_outside_paths: true,
        ..LoadOptions::default()
    };
    assert_eq!(Mesh::load_with(&model, &allow).unwrap().1.triangles, 1);
}

#[test]
fn files_over_the_size_limit_are_refused_before_reading() {
    let dir = tempfile::tempdir().unwrap();
    let obj = write(
        &dir.path().join("m.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    );
    let small = LoadOptions {
        max_file_bytes: 10,
        ..LoadOptions::default()
    };
    assert_eq!(
        Mesh::load_with(&obj, &small).unwrap_err().to_string(),
        format!(
            "{}: the file has 32 bytes, over the limit of 10 bytes for mesh files",
            obj.display()
        )
    );
    // The cap applies to external buffers too: a padded 64 KiB buffer over a cap the
    // model itself fits in.
    let mut bin = triangle_bin();
    bin.resize(64 << 10, 0);
    write(&dir.path().join("tri.bin"), bin);
    let model = write(&dir.path().join("m.gltf"), gltf("tri.bin", 1));
    let cap = LoadOptions {
        max_file_bytes: 4096,
        ..LoadOptions::default()
    };
    assert_eq!(
        Mesh::load_with(&model, &cap).unwrap_err().to_string(),
        format!(
            "{0}: buffer 0 (\"tri.bin\"): {1}: the file has 65536 bytes, over the limit of \
             4096 bytes for mesh files",
            model.display(),
            dir.path().join("tri.bin").display()
        )
    );
    assert_eq!(Mesh::load(&model).unwrap().1.triangles, 1);
}

#[test]
fn a_folder_named_like_a_mesh_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("x.obj");
    std::fs::create_dir(&folder).unwrap();
    assert_eq!(
        Mesh::load(&folder).unwrap_err().to_string(),
        format!("{}: it is a folder, not a regular file", folder.display())
    );
}

#[cfg(unix)]
#[test]
fn a_scene_that_is_a_device_is_refused() {
    let err = LoadedScene::load(Path::new("/dev/zero")).unwrap_err();
    assert_eq!(
        err.to_string(),
        "/dev/zero: it is a device, not a regular file"
    );
}

#[test]
fn the_triangle_limit_stops_a_gltf_before_decoding() {
    // 5 instances of one triangle; 4 allowed.
    let text = gltf("tri.bin", 5);
    let files = |_: &Path| Some(triangle_bin());
    let four = LoadOptions {
        max_triangles: 4,
        ..LoadOptions::default()
    };
    let err = load_gltf_bytes(text.as_bytes(), &four, &files).unwrap_err();
    assert!(
        matches!(
            err,
            SimError::TriangleLimit {
                at_least: 5,
                limit: 4,
                ..
            }
        ),
        "{err:?}"
    );
    assert_eq!(
        err.to_string(),
        "<memory>: the mesh has at least 5 triangles, over the limit of 4"
    );
    let five = LoadOptions {
        max_triangles: 5,
        ..LoadOptions::default()
    };
    let (_, report) = load_gltf_bytes(text.as_bytes(), &five, &files).unwrap();
    assert_eq!(report.triangles, 5);
}

#[test]
fn the_memory_limit_is_checked_from_the_triangle_count_before_subdividing() {
    // 2 triangles at n = 2048 are 2 × 4 Mi fragments × 60.125 B = 481 MiB, over 256 MiB:
    // refused with the scene's message, from the face count alone.
    let dir = tempfile::tempdir().unwrap();
    write(
        &dir.path().join("m.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n",
    );
    let scene = write(
        &dir.path().join("s.toml"),
        "[mesh]\npath = \"m.obj\"\nsubdivision = 2048\n[simulation]\nmemory_limit_mib = 256\n",
    );
    let err = LoadedScene::load(&scene).unwrap().build().unwrap_err();
    assert_eq!(
        err.to_string(),
        format!(
            "{}: 8388608 fragments would need 481.0 MiB, over the limit of 256 MiB \
             (raise simulation.memory_limit_mib or lower mesh.subdivision)",
            scene.display()
        )
    );
}
