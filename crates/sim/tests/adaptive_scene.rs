//! `[mesh] subdivision = "adaptive"` and its keys (docs/model.md §6, §7): parsing,
//! defaults, validation by key name, a round trip, and what building such a scene gives.
#![allow(clippy::unwrap_used, missing_docs)]

use std::path::Path;

use exploder_sim::scene::Subdivision;
use exploder_sim::subdivide::AdaptiveParams;
use exploder_sim::{LoadedScene, Scene};

fn scene(mesh_keys: &str) -> String {
    format!("[mesh]\npath = \"bunny.obj\"\n{mesh_keys}\n\n[[bomb]]\nposition = [0.3, 0.0, 0.0]\n")
}

fn parse(text: &str) -> Result<Scene, String> {
    Scene::from_toml_str(text, Path::new("scenes/test.toml")).map_err(|e| e.to_string())
}

#[test]
fn adaptive_keys_parse_with_their_defaults() {
    let s = parse(&scene("subdivision = \"adaptive\"")).unwrap();
    assert_eq!(s.mesh.subdivision, Subdivision::Adaptive);
    assert_eq!(
        s.mesh.adaptive(),
        Some(AdaptiveParams {
            max_fragments: 200_000,
            max_subdivision: 64,
            exponent: 1.0
        })
    );
    let s = parse(&scene(
        "subdivision = \"adaptive\"\nmax_fragments = 5000\nmax_subdivision = 8\nadaptive_exponent = 0.5",
    ))
    .unwrap();
    assert_eq!(
        s.mesh.adaptive(),
        Some(AdaptiveParams {
            max_fragments: 5000,
            max_subdivision: 8,
            exponent: 0.5
        })
    );
    // An integer is still a uniform n, without adaptive parameters.
    let s = parse(&scene("subdivision = 3")).unwrap();
    assert_eq!(s.mesh.subdivision, Subdivision::Uniform(3));
    assert_eq!(s.mesh.adaptive(), None);
}

#[test]
fn adaptive_scene_round_trips_through_toml() {
    let s = parse(&scene(
        "subdivision = \"adaptive\"\nmax_fragments = 7000\nadaptive_exponent = 2.0",
    ))
    .unwrap();
    let text = s.to_toml_string();
    assert!(text.contains("subdivision = \"adaptive\""), "{text}");
    assert_eq!(parse(&text).unwrap(), s);
    let u = parse(&scene("subdivision = 4")).unwrap();
    let text = u.to_toml_string();
    assert!(text.contains("subdivision = 4"), "{text}");
    assert!(!text.contains("max_fragments"), "{text}");
}

#[test]
fn bad_adaptive_values_are_rejected_by_name() {
    let cases = [
        ("max_fragments = 0", "mesh.max_fragments"),
        ("max_subdivision = 0", "mesh.max_subdivision"),
        ("adaptive_exponent = -0.5", "mesh.adaptive_exponent"),
        ("adaptive_exponent = nan", "mesh.adaptive_exponent"),
        ("adaptive_exponent = inf", "mesh.adaptive_exponent"),
    ];
    for (line, key) in cases {
        let e = parse(&scene(&format!("subdivision = \"adaptive\"\n{line}"))).unwrap_err();
        assert!(e.starts_with("scenes/test.toml: "), "{line}: {e}");
        assert!(e.contains(key), "{line}: error should name {key}: {e}");
    }
}

#[test]
fn adaptive_keys_need_an_adaptive_scene() {
    for (line, key) in [
        ("max_fragments = 100", "mesh.max_fragments"),
        ("max_subdivision = 4", "mesh.max_subdivision"),
        ("adaptive_exponent = 1.0", "mesh.adaptive_exponent"),
    ] {
        let e = parse(&scene(&format!("subdivision = 2\n{line}"))).unwrap_err();
        assert!(e.contains(key) && e.contains("adaptive"), "{line}: {e}");
    }
}

#[test]
fn other_subdivision_values_and_unknown_keys_are_refused() {
    for bad in [
        "subdivision = \"fine\"",
        "subdivision = -2",
        "subdivision = 2.5",
        "subdivision = \"adaptive\"\nmax_fragment = 10",
    ] {
        let e = parse(&scene(bad)).unwrap_err();
        assert!(e.starts_with("scenes/test.toml: "), "{bad}: {e}");
    }
    let e = parse(&scene("subdivision = \"fine\"")).unwrap_err();
    assert!(e.contains("adaptive"), "{e}");
}

fn build(mesh_keys: &str, dir: &Path) -> Result<exploder_sim::scene::BuiltScene, String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/bunny.obj");
    let text = scene(mesh_keys).replace("bunny.obj", &root.display().to_string());
    let path = dir.join("adaptive.toml");
    std::fs::write(&path, text).unwrap();
    let loaded = LoadedScene::load(&path).map_err(|e| e.to_string())?;
    loaded.build().map_err(|e| e.to_string())
}

#[test]
fn an_adaptive_scene_builds_within_its_budget() {
    let dir = tempfile::tempdir().unwrap();
    let built = build(
        "subdivision = \"adaptive\"\nmax_fragments = 20000",
        dir.path(),
    )
    .unwrap();
    let count = built.plan.fragment_count();
    assert_eq!(built.simulation.fragments.len(), count);
    assert!((19_000..=20_000).contains(&count), "{count}");
    assert!(
        built.report.warnings.is_empty(),
        "{:?}",
        built.report.warnings
    );
    let levels: Vec<u32> = (0..built.plan.triangles())
        .map(|t| built.plan.level(t))
        .collect();
    assert!(levels.iter().min() < levels.iter().max(), "levels vary");
}

#[test]
fn a_budget_below_the_triangle_count_warns_and_cuts_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let built = build(
        "subdivision = \"adaptive\"\nmax_fragments = 100",
        dir.path(),
    )
    .unwrap();
    let triangles = built.report.triangles;
    assert_eq!(built.plan.fragment_count(), triangles);
    assert_eq!(built.report.warnings.len(), 1);
    let w = &built.report.warnings[0];
    assert!(
        w.contains("mesh.max_fragments = 100") && w.contains(&triangles.to_string()),
        "{w}"
    );
}

#[test]
fn the_memory_limit_counts_the_adaptive_plan() {
    let dir = tempfile::tempdir().unwrap();
    let e = build(
        "subdivision = \"adaptive\"\nmax_fragments = 10000000\n\n[simulation]\nmemory_limit_mib = 1",
        dir.path(),
    )
    .unwrap_err();
    assert!(e.contains("over the limit of 1 MiB"), "{e}");
    assert!(e.contains("lower mesh.max_fragments"), "{e}");
}
