//! A scene handed in as text with its files in memory (as a page hands them): it builds,
//! rebuilds on Apply and takes a new mesh without touching the disk, and comes back out
//! as TOML.
#![allow(clippy::unwrap_used, missing_docs)]

use std::path::Path;
use std::sync::Arc;

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use exploder_sim::LoadedScene;
use exploder_sim::mesh::{LoadOptions, MemoryFiles};
use exploder_viewer::{AppConfig, ExploderApp};

/// A bare name, as a page names it: its files are keyed as the scene names them, and
/// none of them is on disk (beside the tests' working folder), so only memory answers.
const SCENE_PATH: &str = "page.toml";

const SCENE: &str = r#"
[mesh]
path = "meshes/quad.obj"
subdivision = 3
normalize = false

[simulation]
fps = 10.0
duration = 1.0

[[bomb]]
position = [0.5, 0.5, 0.5]
"#;

const QUAD: &str = "v 0 0 0\nv 2 0 0\nv 2 2 0\nv 0 2 0\nf 1 2 3\nf 1 3 4\n";
const TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

fn files(entries: &[(&str, &str)]) -> MemoryFiles {
    entries
        .iter()
        .map(|(k, v)| (k.to_string(), v.as_bytes().to_vec()))
        .collect()
}

fn app() -> ExploderApp {
    let loaded = LoadedScene::from_text(SCENE, Path::new(SCENE_PATH)).unwrap();
    let config = AppConfig {
        load: LoadOptions {
            files: Some(Arc::new(files(&[("meshes/quad.obj", QUAD)]))),
            ..LoadOptions::default()
        },
        ..AppConfig::default()
    };
    ExploderApp::new(None, loaded, config).unwrap()
}

#[test]
fn a_scene_from_memory_builds_seeks_and_names_its_engine() {
    let mut app = app();
    // Two triangles cut 3 × 3.
    assert_eq!(app.engine().fragment_count(), 18);
    assert_eq!(app.mesh_bounds().1, glam::Vec3::new(2.0, 2.0, 0.0));
    assert_eq!(app.seek(0.54), 5);
    assert_eq!(app.target_frame(), 5);
    assert!(!app.is_playing());
    assert_eq!(app.seek(99.0), 10, "clamped to the last frame");
    assert_eq!(
        app.backend_summary(),
        "cpu engine; no 3D view: no wgpu device: the 3D view is not drawn"
    );
}

#[test]
fn apply_in_the_mesh_section_rebuilds_from_the_same_files() {
    let mut h = Harness::builder()
        .with_size([1280.0, 720.0])
        .build_ui_state(|ui, app: &mut ExploderApp| app.ui(ui), app());
    h.run_steps(2);
    h.get_by_label("normalise").click();
    h.run_steps(1);
    h.get_by_label("Apply").click();
    h.run_steps(2);
    let app = h.state();
    assert_eq!(app.error(), None);
    assert!(app.scene().mesh.normalize);
    assert_eq!(app.engine().fragment_count(), 18);
    // Centred and scaled to radius 1: the quad's half diagonal is √2.
    let (lo, hi) = app.mesh_bounds();
    let r = std::f32::consts::FRAC_1_SQRT_2;
    assert!(
        (hi - glam::Vec3::new(r, r, 0.0)).abs().max_element() < 1e-6,
        "{hi}"
    );
    assert!(
        (lo + glam::Vec3::new(r, r, 0.0)).abs().max_element() < 1e-6,
        "{lo}"
    );
}

#[test]
fn a_dropped_mesh_replaces_the_mesh_and_a_broken_scene_keeps_it() {
    let mut app = app();
    assert!(app.replace_mesh(
        Path::new("drop/tri.obj"),
        &files(&[("drop/tri.obj", TRIANGLE)])
    ));
    assert_eq!(app.engine().fragment_count(), 9);
    assert_eq!(app.scene().mesh.path, Path::new("drop/tri.obj"));
    assert_eq!(app.scene().bombs.len(), 1, "the bombs stay");
    // The files held before are still there for what names them.
    let held = app.load_options().files.as_deref().unwrap();
    assert_eq!(
        held.keys().collect::<Vec<_>>(),
        ["drop/tri.obj", "meshes/quad.obj"]
    );

    let broken = SCENE.replace("meshes/quad.obj", "meshes/missing.obj");
    assert!(!app.open_text(
        &broken,
        Path::new("other.toml"),
        Arc::new(MemoryFiles::new())
    ));
    let error = app.error().unwrap();
    assert!(
        error.starts_with("could not open other.toml (kept the previous scene): "),
        "{error}"
    );
    assert_eq!(app.engine().fragment_count(), 9);
    assert_eq!(app.load_options().files.as_deref().unwrap().len(), 2);

    let text = SCENE.replace("subdivision = 3", "subdivision = 2");
    let other = Arc::new(files(&[("meshes/quad.obj", QUAD)]));
    assert!(app.open_text(&text, Path::new("other.toml"), other.clone()));
    assert_eq!(app.engine().fragment_count(), 8);
    assert_eq!(app.scene_path(), Path::new("other.toml"));
    assert_eq!(app.load_options().files, Some(other));
}

#[test]
fn the_scene_comes_back_as_toml_with_the_camera() {
    let app = app();
    let text = app.scene_toml();
    let back = LoadedScene::from_text(&text, Path::new(SCENE_PATH)).unwrap();
    let mut expected = app.scene().clone();
    expected.camera = back.scene.camera.clone();
    assert!(back.scene.camera.is_some());
    assert_eq!(back.scene, expected);
    assert_eq!(back.scene.mesh.path, Path::new("meshes/quad.obj"));
}
