//! Scenes built from files held in memory (the browser build) equal the same scenes built
//! from disk, bit for bit, and fail with the same messages, naming the key for the path.
#![allow(clippy::unwrap_used, missing_docs)]

use std::path::{Path, PathBuf};
use std::sync::Arc;

use exploder_sim::LoadedScene;
use exploder_sim::mesh::{LoadOptions, MemoryFiles};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// `assets/scenes/NAME` and, keyed relative to the scenes folder as a page keys them, the
/// files its mesh reads.
fn in_memory(name: &str, keys: &[&str]) -> (String, MemoryFiles) {
    let scenes = repo().join("assets/scenes");
    let text = std::fs::read_to_string(scenes.join(name)).unwrap();
    let files = keys
        .iter()
        .map(|k| (k.to_string(), std::fs::read(scenes.join(k)).unwrap()))
        .collect();
    (text, files)
}

fn with_files(files: MemoryFiles) -> LoadOptions {
    LoadOptions {
        files: Some(Arc::new(files)),
        ..LoadOptions::default()
    }
}

#[test]
fn two_bombs_from_memory_equals_disk() {
    let (text, files) = in_memory("two_bombs.toml", &["../bunny.obj"]);
    let disk = LoadedScene::load(&repo().join("assets/scenes/two_bombs.toml"))
        .unwrap()
        .build()
        .unwrap();
    let loaded = LoadedScene::from_text(&text, Path::new("two_bombs.toml")).unwrap();
    let memory = loaded.build_with(&with_files(files)).unwrap();
    assert_eq!(memory.simulation.fragments.len(), 58_784);
    assert_eq!(memory.simulation.fragments, disk.simulation.fragments);
    assert_eq!(memory.mesh_path, Path::new("../bunny.obj"));
}

#[test]
fn textured_from_memory_reads_the_mtl_and_texture() {
    let keys = [
        "../textured/sphere.obj",
        "../textured/sphere.mtl",
        "../textured/checker.png",
    ];
    let (text, files) = in_memory("textured.toml", &keys);
    let disk = LoadedScene::load(&repo().join("assets/scenes/textured.toml"))
        .unwrap()
        .build()
        .unwrap();
    let loaded = LoadedScene::from_text(&text, Path::new("textured.toml")).unwrap();
    let memory = loaded.build_with(&with_files(files)).unwrap();
    assert!(
        memory.report.warnings.is_empty(),
        "{:?}",
        memory.report.warnings
    );
    assert_eq!(memory.simulation.fragments, disk.simulation.fragments);
    let (m, d) = (memory.look.unwrap(), disk.look.unwrap());
    assert_eq!(m.uv, d.uv);
    assert_eq!(m.normal, d.normal);
    assert_eq!(m.materials.len(), d.materials.len());
    let texture = |l: &exploder_sim::subdivide::Look| {
        l.materials[0]
            .base_color_texture
            .as_ref()
            .map(|t| (t.width, t.height, t.rgba.clone()))
    };
    assert!(texture(&m).is_some());
    assert_eq!(texture(&m), texture(&d));

    // Without the texture the mesh loads and warns, naming the key.
    let (_, mut partial) = in_memory("textured.toml", &keys[..2]);
    partial.insert("x", Vec::new());
    let built = loaded.build_with(&with_files(partial)).unwrap();
    let warning = built.report.warnings.join("\n");
    assert!(warning.contains("../textured/checker.png"), "{warning}");
}

#[test]
fn a_missing_mesh_reads_as_on_disk() {
    let loaded = LoadedScene::from_text(
        "[mesh]\npath = \"meshes/gone.obj\"\n",
        Path::new("scene.toml"),
    )
    .unwrap();
    let err = loaded
        .build_with(&with_files(MemoryFiles::new()))
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "meshes/gone.obj: No such file or directory (os error 2)"
    );
    let dir = tempfile::tempdir().unwrap();
    let disk = LoadedScene::from_text(
        "[mesh]\npath = \"meshes/gone.obj\"\n",
        &dir.path().join("scene.toml"),
    )
    .unwrap();
    let on_disk = disk.build().unwrap_err().to_string();
    assert!(
        on_disk.ends_with("meshes/gone.obj: No such file or directory (os error 2)"),
        "{on_disk}"
    );
}

#[test]
fn caps_and_the_folder_rule_hold_in_memory() {
    let tri = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nmtllib ../../x.mtl\n".to_vec();
    let files: MemoryFiles = [("m.obj".to_string(), tri)].into_iter().collect();
    let loaded = LoadedScene::from_text("[mesh]\npath = \"m.obj\"\n", Path::new("s.toml")).unwrap();
    let err = loaded.build_with(&with_files(files.clone())).unwrap_err();
    assert!(
        err.to_string().contains("outside the model's folder"),
        "{err}"
    );
    let small = LoadOptions {
        max_file_bytes: 8,
        ..with_files(files)
    };
    let err = loaded.build_with(&small).unwrap_err().to_string();
    assert!(
        err.starts_with("m.obj: the file has 51 bytes, over the limit of 8"),
        "{err}"
    );
}
