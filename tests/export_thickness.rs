//! `exploder export` with thickness (`[render] thickness`, `--thickness`): each
//! fragment's mesh is the renderer's prism, 8 triangles (24 vertices) with flat
//! normals, its caps exactly the thickness apart along the face normal; `--thickness 0`
//! writes the flat triangles of a scene without it; the Khronos validator is clean on
//! both; bad values of the option are refused naming it, with exit 2.
#![allow(missing_docs)]

use std::path::Path;
use std::process::Output;

use exploder_tests::cli::{run_in_root, text};
use exploder_tests::glb::{accessor_f32s, glb_chunks};
use exploder_tests::gpu::repo_root;
use exploder_tests::js::validates_cleanly;
use glam::Vec3;

fn exploder(args: &[&str]) -> Output {
    run_in_root(env!("CARGO_BIN_EXE_exploder-e2e"), args)
}

/// The bunny's 3674 triangles, normalised (bounding radius 1), paper mode, one bomb,
/// with `[render] thickness = 0.03`.
fn thick_scene(dir: &Path) -> String {
    let bunny = repo_root().join("assets/bunny.obj");
    let path = dir.join("thick.toml");
    std::fs::write(
        &path,
        format!(
            "[mesh]\npath = {:?}\nsubdivision = 1\n\n[simulation]\nfps = 60.0\nsubsteps = 4\n\
             duration = 1.0\n\n[[bomb]]\nposition = [0.55, 0.1, -0.1]\nstart = 0.0\n\
             duration = 0.3\na = 0.12\nb = 0.0\nc = 0.04\nexpansion = 3.0\n\n\
             [render]\nthickness = 0.03\n",
            bunny.display().to_string()
        ),
    )
    .expect("write the scene");
    path.display().to_string()
}

fn export(scene: &str, out: &Path, extra: &[&str]) -> Output {
    let out = out.display().to_string();
    let mut args = vec![
        "export", scene, "-o", &out, "--engine", "cpu", "--frames", "3",
    ];
    args.extend_from_slice(extra);
    exploder(&args)
}

/// Each mesh's POSITION (and NORMAL, where present) as points.
fn meshes(glb: &Path) -> Vec<(Vec<Vec3>, Option<Vec<Vec3>>)> {
    let (doc, bin) = glb_chunks(&std::fs::read(glb).expect("the export"));
    let points = |a: &serde_json::Value| -> Vec<Vec3> {
        let accessor = &doc["accessors"][a.as_u64().expect("an accessor") as usize];
        let v = accessor_f32s(&doc, &bin, accessor);
        v.chunks_exact(3).map(Vec3::from_slice).collect()
    };
    doc["meshes"]
        .as_array()
        .expect("meshes")
        .iter()
        .map(|m| {
            let attr = &m["primitives"][0]["attributes"];
            let normals = attr.get("NORMAL").map(points);
            (points(&attr["POSITION"]), normals)
        })
        .collect()
}

#[test]
fn the_scenes_thickness_exports_prisms_with_caps_a_thickness_apart() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let scene = thick_scene(tmp.path());
    let thick = tmp.path().join("thick.glb");
    let flat = tmp.path().join("flat.glb");
    let o = export(&scene, &thick, &[]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("thickness   0.03"),
        "{}",
        text(&o)
    );
    let o = export(&scene, &flat, &["--thickness", "0"]);
    assert!(o.status.success(), "{}", text(&o));
    let (thick_meshes, flat_meshes) = (meshes(&thick), meshes(&flat));
    assert_eq!((thick_meshes.len(), flat_meshes.len()), (3674, 3674));
    // The bunny is normalised: the tolerance is 1e-6 × its bounding radius 1.
    let tol = 1e-6;
    for ((p, normals), (f, _)) in thick_meshes.iter().zip(&flat_meshes) {
        assert_eq!((p.len(), f.len()), (24, 3));
        let normals = normals.as_ref().expect("flat normals");
        assert_eq!(normals.len(), 24);
        let n = (f[1] - f[0]).cross(f[2] - f[0]);
        if n.length() < 1e-6 {
            continue;
        }
        let n = n.normalize();
        // The + cap is the flat triangle moved by +t/2 along n, the − cap by −t/2
        // (corners 0, 2, 1).
        for (j, k) in [(0, 0), (1, 1), (2, 2), (3, 0), (4, 2), (5, 1)] {
            let s = if j < 3 { 0.015 } else { -0.015 };
            let d = (p[j] - (f[k] + n * s)).length();
            assert!(d < tol, "vertex {j}: off by {d}");
        }
        let separation = (p[0] - p[3]).dot(n);
        assert!((separation - 0.03).abs() < tol, "{separation}");
        // Flat normals: each triangle's three alike, unit, the caps ±n.
        for t in normals.chunks_exact(3) {
            assert!(t[0] == t[1] && t[1] == t[2] && (t[0].length() - 1.0).abs() < 1e-5);
        }
        assert!((normals[0] - n).length() < 1e-5 && (normals[3] + n).length() < 1e-5);
    }
    validates_cleanly(&[thick, flat]);
}

#[test]
fn the_option_overrides_the_scene_and_bad_values_are_refused() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let scene = thick_scene(tmp.path());
    let glb = tmp.path().join("thicker.glb");
    let o = export(&scene, &glb, &["--thickness", "0.1"]);
    assert!(o.status.success(), "{}", text(&o));
    let (p, _) = &meshes(&glb)[0];
    let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
    assert!(((p[0] - p[3]).dot(n) - 0.1).abs() < 1e-6);
    for bad in ["-0.1", "nan", "inf", "thick"] {
        let out = tmp.path().join("bad.glb");
        let o = export(&scene, &out, &["--thickness", bad]);
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", text(&o));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.starts_with("error: ") && err.contains("--thickness"),
            "{bad}: {err}"
        );
        assert!(!out.exists(), "{bad}: written");
    }
}
