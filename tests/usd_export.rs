//! `exploder export -o FILE.usda` end to end, read by our own parser of the text and by
//! real readers: Pixar's `usd-core` (`pxr.Usd.Stage.Open`, the Python named by
//! `EXPLODER_USD_PYTHON`) and Blender 5.0's USD importer (`bpy.ops.wm.usd_import`, the
//! Python named by `EXPLODER_BPY_PYTHON`). Every check compares points with
//! `simulate --until t --dump-obj` as f32 bit patterns (the same engine readback, so
//! bit for bit). Without a reader's variable its test prints a skip notice; under CI a
//! missing one fails. A stopped export leaves nothing behind.
#![allow(missing_docs)]

use std::collections::BTreeMap;
use std::path::Path;
use std::process::{Command, Output};

use exploder_tests::cli::{interrupted_debris_export, run_in_root, stdout, text};
use exploder_tests::files::listing;
use exploder_tests::gpu::in_ci;
use exploder_tests::point_cache::{FRAGMENTS, grid_scene, obj_vertices};

const FPS: f32 = 60.0;
const FRAMES: u64 = 12;
/// The frames whose points every reader compares with the simulation.
const CHECKED: [u64; 3] = [0, FRAMES / 2, FRAMES - 1];

fn exploder(args: &[&str]) -> Output {
    run_in_root(env!("CARGO_BIN_EXE_exploder-e2e"), args)
}

/// Exports the grid scene to `dir/grid.usda` (frames 0..FRAMES on the CPU engine) and
/// returns the layer's path, the scene and the simulation's points at [`CHECKED`].
fn export_grid(dir: &Path) -> (std::path::PathBuf, String, BTreeMap<u64, Vec<[f32; 3]>>) {
    let scene = grid_scene(dir);
    let usda = dir.join("out/grid.usda");
    let frames = FRAMES.to_string();
    let o = exploder(&[
        "export",
        &scene,
        "-o",
        &usda.display().to_string(),
        "--engine",
        "cpu",
        "--frames",
        &frames,
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(stdout(&o).contains("(USDA)"), "{}", text(&o));
    let mut want = BTreeMap::new();
    for k in CHECKED {
        let path = dir.join(format!("dump-{k}.obj"));
        let t = (k as f32 / FPS).to_string();
        let p = path.display().to_string();
        let o = exploder(&[
            "simulate",
            &scene,
            "--engine",
            "cpu",
            "--until",
            &t,
            "--dump-obj",
            &p,
        ]);
        assert!(o.status.success(), "{}", text(&o));
        want.insert(k, obj_vertices(&path));
    }
    (usda, scene, want)
}

/// The layer's samples as our parser reads them: time code → points.
fn samples(text: &str) -> BTreeMap<u64, Vec<[f32; 3]>> {
    let start = text
        .find("    point3f[] points.timeSamples = {\n")
        .expect("the samples");
    let body = &text[start..];
    let mut out = BTreeMap::new();
    for line in body.lines().skip(1) {
        let Some((k, rest)) = line.trim().split_once(": [") else {
            assert_eq!(line, "    }", "the samples end the prim");
            break;
        };
        let rest = rest.strip_suffix("],").expect("a sample ends in ],");
        let points = rest
            .trim_start_matches('(')
            .trim_end_matches(')')
            .split("), (")
            .map(|p| {
                let v: Vec<f32> = p.split(", ").map(|x| x.parse().expect("a float")).collect();
                [v[0], v[1], v[2]]
            })
            .collect();
        out.insert(k.parse().expect("a time code"), points);
    }
    out
}

fn bits(points: &[[f32; 3]]) -> Vec<u32> {
    points.iter().flatten().map(|c| c.to_bits()).collect()
}

#[test]
fn the_layer_holds_every_frame_as_the_simulation() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let (usda, _, want) = export_grid(tmp.path());
    let text = std::fs::read_to_string(&usda).expect("the layer reads");
    let head = "#usda 1.0\n(\n    defaultPrim = \"explosion\"\n    doc = \"exploder export: \
                200 fragments, point 3i+j = corner j of fragment i\"\n    endTimeCode = 11\n    \
                framesPerSecond = 60\n    metersPerUnit = 1\n    startTimeCode = 0\n    \
                timeCodesPerSecond = 60\n    upAxis = \"Y\"\n)\n\ndef Mesh \"explosion\"\n{\n    \
                uniform bool doubleSided = true\n";
    assert!(text.starts_with(head), "{:.600}", text);
    let line = |p: &str| {
        text.lines()
            .find_map(|l| l.strip_prefix(p))
            .unwrap_or_else(|| panic!("no {p}"))
    };
    let counts = line("    int[] faceVertexCounts = [");
    assert_eq!(counts, format!("{}]", vec!["3"; FRAGMENTS].join(", ")));
    let indices: Vec<String> = (0..3 * FRAGMENTS).map(|i| i.to_string()).collect();
    let got = line("    int[] faceVertexIndices = [");
    assert_eq!(got, format!("{}]", indices.join(", ")));
    // The grid has texture coordinates; its fragments rotate, so no normals.
    assert_eq!(
        line("    texCoord2f[] primvars:st = [")
            .split("), (")
            .count(),
        600
    );
    assert!(text.contains("] (\n        interpolation = \"faceVarying\"\n    )\n"));
    assert!(!text.contains("normals"), "rotating fragments: no normals");
    assert!(text.contains("    uniform token subdivisionScheme = \"none\"\n"));
    // The grid's first 50 triangles have no material, the next 100 the checker, the last
    // 50 the plain red one: a subset each, bound to its material.
    let indices = |a: usize, b: usize| {
        let i: Vec<String> = (a..b).map(|i| i.to_string()).collect();
        format!("        int[] indices = [{}]\n", i.join(", "))
    };
    let checker = format!(
        "    def GeomSubset \"checker\" (\n        prepend apiSchemas = [\"MaterialBindingAPI\"]\n    \
         )\n    {{\n        uniform token elementType = \"face\"\n        uniform token familyName = \
         \"materialBind\"\n{}        rel material:binding = </explosion/Looks/checker>\n    }}\n",
        indices(50, 150)
    );
    assert!(text.contains(&checker), "{checker}");
    assert!(text.contains(&indices(150, 200)));
    assert!(text.contains("                color3f inputs:diffuseColor = (0.8, 0.1, 0.1)\n"));
    assert!(text.contains("                asset inputs:file = @./grid_0.png@\n"));
    assert!(text.ends_with("],\n    }\n}\n"), "the braces are closed");
    let s = samples(&text);
    assert_eq!(
        s.keys().copied().collect::<Vec<_>>(),
        (0..FRAMES).collect::<Vec<_>>()
    );
    assert!(s.values().all(|p| p.len() == 3 * FRAGMENTS));
    for (k, points) in &want {
        assert_eq!(bits(&s[k]), bits(points), "frame {k}");
    }
    assert!(s[&0] != s[&(FRAMES - 1)], "the bomb moved the fragments");
    assert_eq!(
        listing(&tmp.path().join("out")),
        ["grid.usda", "grid_0.png"]
    );
    let png = std::fs::read(tmp.path().join("out/grid_0.png")).expect("the texture");
    let source = std::fs::read(tmp.path().join("checker.png")).expect("the source");
    assert!(png == source, "the texture's bytes as read");
}

/// The Python named by `var`, or None (skip) outside CI.
fn reader(var: &str) -> Option<String> {
    match std::env::var(var) {
        Ok(v) if !v.is_empty() => Some(v),
        _ if in_ci() => panic!("CI=true and {var} is not set: .ci/run sets it"),
        _ => {
            eprintln!("SKIPPED: set {var} to read the USD export with it");
            None
        }
    }
}

/// Writes what a reader must find to `dir/want.json`: the frame range, fps, point count
/// and the checked frames' points as f32 bit patterns.
fn want_json(dir: &Path, want: &BTreeMap<u64, Vec<[f32; 3]>>) -> std::path::PathBuf {
    let frames: serde_json::Map<String, serde_json::Value> = want
        .iter()
        .map(|(k, p)| (k.to_string(), serde_json::json!(bits(p))))
        .collect();
    let json = serde_json::json!({
        "start": 0, "end": FRAMES - 1, "fps": FPS, "points": 3 * FRAGMENTS, "frames": frames,
    });
    let path = dir.join("want.json");
    std::fs::write(&path, json.to_string()).expect("want.json is written");
    path
}

/// Runs `python -c script usda want.json`, which must print `ok`.
fn run_reader(python: &str, script: &str, usda: &Path, want: &Path) {
    let o = Command::new(python)
        .arg("-c")
        .arg(script)
        .arg(usda)
        .arg(want)
        .output()
        .expect("the reader's Python starts");
    assert!(o.status.success(), "{}", text(&o));
    assert!(stdout(&o).lines().any(|l| l == "ok"), "{}", text(&o));
}

const PXR_CHECK: &str = r#"
import json, os, struct, sys
from pxr import Usd, UsdGeom, UsdShade
want = json.load(open(sys.argv[2]))
stage = Usd.Stage.Open(sys.argv[1])
assert UsdGeom.GetStageUpAxis(stage) == "Y"
assert UsdGeom.GetStageMetersPerUnit(stage) == 1.0
assert stage.GetTimeCodesPerSecond() == want["fps"], stage.GetTimeCodesPerSecond()
assert stage.GetFramesPerSecond() == want["fps"]
assert stage.GetStartTimeCode() == want["start"] and stage.GetEndTimeCode() == want["end"]
mesh = UsdGeom.Mesh(stage.GetDefaultPrim())
assert mesh and stage.GetDefaultPrim().GetPath() == "/explosion"
n = want["points"]
assert list(mesh.GetFaceVertexCountsAttr().Get()) == [3] * (n // 3)
assert list(mesh.GetFaceVertexIndicesAttr().Get()) == list(range(n))
assert mesh.GetSubdivisionSchemeAttr().Get() == "none"
assert mesh.GetDoubleSidedAttr().Get() is True
st = UsdGeom.PrimvarsAPI(mesh).GetPrimvar("st")
assert st.GetInterpolation() == "faceVarying" and len(st.Get()) == n
subsets = UsdShade.MaterialBindingAPI(mesh).GetMaterialBindSubsets()
assert [s.GetPrim().GetName() for s in subsets] == ["checker", "plain"], subsets
assert list(subsets[0].GetIndicesAttr().Get()) == list(range(50, 150))
assert list(subsets[1].GetIndicesAttr().Get()) == list(range(150, 200))
bound = [UsdShade.MaterialBindingAPI(s.GetPrim()).ComputeBoundMaterial()[0] for s in subsets]
assert [str(m.GetPath()) for m in bound] == ["/explosion/Looks/checker", "/explosion/Looks/plain"]
surface = bound[1].ComputeSurfaceSource()[0]
assert surface.GetIdAttr().Get() == "UsdPreviewSurface"
assert tuple(surface.GetInput("diffuseColor").Get()) == tuple(struct.unpack("3f", struct.pack("3f", 0.8, 0.1, 0.1)))
texture = bound[0].GetPrim().GetChild("texture")
path = texture.GetAttribute("inputs:file").Get()
assert path.resolvedPath.endswith("grid_0.png") and os.path.exists(path.resolvedPath), path
points = mesh.GetPointsAttr()
assert points.GetTimeSamples() == [float(k) for k in range(want["start"], want["end"] + 1)]
for k, b in want["frames"].items():
    p = points.Get(float(k))
    assert len(p) == n
    got = [struct.unpack("<I", struct.pack("<f", c))[0] for v in p for c in v]
    assert got == b, k
print("ok")
"#;

#[test]
fn usd_core_reads_the_layer() {
    let Some(python) = reader("EXPLODER_USD_PYTHON") else {
        return;
    };
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let (usda, _, want) = export_grid(tmp.path());
    run_reader(&python, PXR_CHECK, &usda, &want_json(tmp.path(), &want));
}

/// Blender's importer turns the Y-up stage Z-up with the object's transform (+90° about
/// x), keeps the points as the mesh's vertices and plays `points` through a Mesh
/// Sequence Cache modifier, time code k at frame k.
const BLENDER_CHECK: &str = r#"
import json, struct, sys
import bpy
want = json.load(open(sys.argv[2]))
bpy.ops.wm.read_factory_settings(use_empty=True)
assert bpy.ops.wm.usd_import(filepath=sys.argv[1]) == {"FINISHED"}
meshes = [o for o in bpy.context.scene.objects if o.type == "MESH"]
assert len(meshes) == 1, meshes
o = meshes[0]
assert len(o.data.vertices) == want["points"] and len(o.data.polygons) == want["points"] // 3
names = sorted(m.name for m in o.data.materials if m)
assert names == ["checker", "plain"], names
faces = [o.data.materials[p.material_index].name for p in o.data.polygons[50:]]
assert faces == ["checker"] * 100 + ["plain"] * 50, faces[:3]
for k, b in want["frames"].items():
    bpy.context.scene.frame_set(int(k))
    e = o.evaluated_get(bpy.context.evaluated_depsgraph_get())
    got = [struct.unpack("<I", struct.pack("<f", c))[0] for v in e.data.vertices for c in v.co]
    assert got == b, k
    v = e.data.vertices[0].co
    w = o.matrix_world @ v
    assert max(abs(w.x - v.x), abs(w.y + v.z), abs(w.z - v.y)) < 1e-6, (w, v)
print("ok")
"#;

#[test]
fn blender_imports_the_layer() {
    let Some(python) = reader("EXPLODER_BPY_PYTHON") else {
        return;
    };
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let (usda, _, want) = export_grid(tmp.path());
    run_reader(&python, BLENDER_CHECK, &usda, &want_json(tmp.path(), &want));
}

#[test]
fn binary_usd_and_existing_layers_are_refused() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let scene = grid_scene(tmp.path());
    let dir = tmp.path().join("out");
    std::fs::create_dir(&dir).expect("a folder");
    let usda = dir.join("x.usda");
    std::fs::write(&usda, b"mine").expect("a file");
    let p = usda.display().to_string();
    let cases: [(Vec<&str>, &str); 5] = [
        (vec!["-o", &p], "x.usda: already exists; pass --overwrite"),
        (
            vec!["-o", "y.usdc"],
            "binary USD (.usd, .usdc, .usdz, --format usd) is not built",
        ),
        (
            vec!["-o", "y.usdz"],
            "write a text layer with -o FILE.usda or --format usda",
        ),
        (vec!["--format", "usd"], "binary USD"),
        (
            vec!["--format", "usda", "-o", "y.pc2"],
            "y.pc2: the file name must end in .usda",
        ),
    ];
    for (extra, needle) in cases {
        let mut a = vec!["export", &scene, "--engine", "cpu"];
        a.extend(extra);
        let o = exploder(&a);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.starts_with("error: ") && err.contains(needle),
            "{needle}: {}",
            text(&o)
        );
    }
    assert_eq!(std::fs::read(&usda).expect("kept"), b"mine");
    let o = exploder(&[
        "export",
        &scene,
        "-o",
        &p,
        "--engine",
        "cpu",
        "--frames",
        "2",
        "--overwrite",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let s = samples(&std::fs::read_to_string(&usda).expect("the layer"));
    assert_eq!(s.keys().copied().collect::<Vec<_>>(), [0, 1]);
    assert_eq!(listing(&dir), ["x.usda", "x_0.png"]);
}

#[test]
fn a_stopped_export_leaves_nothing_behind() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let dir = tmp.path().join("out");
    let o = interrupted_debris_export(env!("CARGO_BIN_EXE_exploder-e2e"), &dir.join("debris.usda"));
    assert_eq!(o.status.code(), Some(130), "{}", text(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("stopped by SIGINT: nothing written"),
        "{}",
        text(&o)
    );
    let empty: [&str; 0] = [];
    assert_eq!(listing(&dir), empty, "no layer, texture or temporary file");
}
