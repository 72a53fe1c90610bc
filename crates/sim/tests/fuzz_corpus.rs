//! The fuzz corpora (`fuzz/corpus/<target>/`: seeds and every crash found, minimised) run
//! through the fuzz targets' entry functions on the stable toolchain: none may panic, the
//! known-good seeds must load, and the hostile ones must be refused with the right error.
#![allow(clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use exploder_sim::SimError;
use exploder_sim::fuzz_targets;

fn corpus(target: &str) -> Vec<(String, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz/corpus")
        .join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(!files.is_empty(), "{} is empty", dir.display());
    files
        .into_iter()
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&p).unwrap())
        })
        .collect()
}

/// Runs every file of `target`'s corpus; `good` lists (file, expected count) that must
/// succeed. Returns the results by file name for further checks.
fn run(
    target: &str,
    entry: fn(&[u8]) -> exploder_sim::Result<usize>,
    good: &[(&str, usize)],
) -> Vec<(String, exploder_sim::Result<usize>)> {
    let results: Vec<_> = corpus(target)
        .into_iter()
        .map(|(name, bytes)| {
            let r = std::panic::catch_unwind(|| entry(&bytes))
                .unwrap_or_else(|_| panic!("{target}/{name} panicked"));
            (name, r)
        })
        .collect();
    for (name, count) in good {
        let (_, r) = results
            .iter()
            .find(|(n, _)| n == name)
            .unwrap_or_else(|| panic!("{target}/{name} is missing"));
        match r {
            Ok(c) => assert_eq!(c, count, "{target}/{name}"),
            Err(e) => panic!("{target}/{name} should load: {e}"),
        }
    }
    results
}

fn error_of<'a>(results: &'a [(String, exploder_sim::Result<usize>)], name: &str) -> &'a SimError {
    match results.iter().find(|(n, _)| n == name) {
        Some((_, Err(e))) => e,
        Some((_, Ok(c))) => panic!("{name} should be refused, got {c}"),
        None => panic!("{name} is missing"),
    }
}

#[test]
fn obj_corpus() {
    let results = run(
        "obj",
        fuzz_targets::obj,
        &[
            ("bunny_head.obj", 167),
            ("two_objects.obj", 2),
            ("quads_pentagon.obj", 5),
            ("faces_forms.obj", 3),
            ("mtllib_inside.obj", 1),
            ("look_mixed.obj", 2),
        ],
    );
    for (name, uri) in [
        ("mtllib_escape.obj", "../../etc/passwd"),
        ("mtllib_absolute.obj", "/etc/passwd"),
    ] {
        assert_eq!(
            error_of(&results, name).to_string(),
            format!("<memory>: line 1: mtllib refers to {uri:?} outside the model's folder")
        );
    }
}

#[test]
fn gltf_corpus() {
    let results = run(
        "gltf",
        fuzz_targets::gltf,
        &[
            ("parent_child.gltf", 1),
            ("triangle.glb", 2),
            ("external_buffer.gltf", 1),
            ("external_inside_dotdot.gltf", 1),
            // The texture does not decode: a warning, and the triangle loads.
            ("material_broken_texture.gltf", 1),
        ],
    );
    let e = error_of(&results, "texcoord_count.gltf").to_string();
    assert!(
        e.contains("TEXCOORD_0 accessor 2 has 2 elements but POSITION has 3"),
        "{e}"
    );
    for (name, what, uri) in [
        (
            "uri_escape.gltf",
            "buffer 0",
            "../../../../../../etc/passwd",
        ),
        ("uri_absolute.gltf", "buffer 0", "/etc/passwd"),
        ("uri_file_scheme.gltf", "buffer 0", "file:///etc/passwd"),
        (
            "uri_percent_escape.gltf",
            "buffer 0",
            "%2e%2e/%2e%2e/etc/passwd",
        ),
        ("image_escape.gltf", "image 0", "../secret.png"),
    ] {
        assert_eq!(
            error_of(&results, name).to_string(),
            format!("<memory>: {what} refers to {uri:?} outside the model's folder")
        );
    }
    // Found by the fuzzer: `gltf::Image::source` panicked on an image with no URI.
    assert_eq!(
        error_of(&results, "crash_image_without_source.gltf").to_string(),
        "<memory>: buffer 0 holds 48 bytes but the file says it has 96"
    );
    let e = error_of(&results, "oversized_accessor.gltf").to_string();
    assert!(
        e.contains(
            "1000000000 elements at offset 0 with stride 12 do not fit in buffer view 0 of 36 bytes"
        ),
        "{e}"
    );
}

#[test]
fn scene_corpus() {
    let results = run(
        "scene",
        fuzz_targets::scene,
        &[
            ("two_bombs.toml", 2),
            ("ball_collision.toml", 0),
            ("minimal.toml", 0),
        ],
    );
    assert!(matches!(
        error_of(&results, "bad_value.toml"),
        SimError::SceneValue { key, .. } if key == "bomb[0].duration"
    ));
}

#[test]
fn subdivision_corpus() {
    // n = 2 over the 5 triangles of quads_pentagon.obj, n = 3 over one triangle, n = 4 over
    // the two of triangle.glb.
    run(
        "subdivision",
        fuzz_targets::subdivision,
        &[
            ("obj_n2.bin", 5 * 4),
            ("gltf_n3.bin", 9),
            ("glb_n4.bin", 2 * 16),
            ("bunny_head_n1.bin", 167),
        ],
    );
}

#[test]
fn subdivision_input_is_capped_before_it_is_decoded() {
    // 2^16 / 16 triangles at n = 4 fit; a face list claiming one more is refused.
    let fits = fuzz_targets::MAX_FUZZ_FRAGMENTS / 16;
    // The first byte, 6, picks OBJ at n = 4.
    let text = format!(
        "\x06v 0 0 0\nv 1 0 0\nv 0 1 0\n{}",
        "f 1 2 3\n".repeat(fits as usize + 1)
    );
    match fuzz_targets::subdivision(text.as_bytes()) {
        Err(SimError::TriangleLimit {
            at_least, limit, ..
        }) => {
            assert_eq!((at_least, limit), (fits + 1, fits));
        }
        other => panic!("expected the triangle limit, got {other:?}"),
    }
}
