//! `exploder export -o FILE.usda` and `-o FILE.usdc` end to end, the text read by our
//! own parser, both layers by real readers: Pixar's `usd-core` (`pxr.Usd.Stage.Open`, the Python named by
//! `EXPLODER_USD_PYTHON`) and Blender 5.0's USD importer (`bpy.ops.wm.usd_import`, the
//! Python named by `EXPLODER_BPY_PYTHON`). Every check compares points with
//! `simulate --until t --dump-obj` as f32 bit patterns (the same engine readback, so
//! bit for bit). Without a reader's variable its test prints a skip notice; under CI a
//! missing one fails. A stopped export leaves nothing behind.
#![allow(missing_docs)]

use std::collections::BTreeMap;
use std::path::Path;

use exploder_tests::cli::interrupted_debris_export;
use exploder_tests::cli::text;
use exploder_tests::files::listing;
use exploder_tests::point_cache::FRAGMENTS;
use exploder_tests::usd::{FRAMES, bits, export_grid, reader, run_reader, simulated, want_json};

const BIN: &str = env!("CARGO_BIN_EXE_exploder-e2e");

/// Exports the grid to `dir/out/grid.EXT`; returns the layer and the simulation's
/// points at the checked frames.
fn grid(dir: &Path, ext: &str) -> (std::path::PathBuf, BTreeMap<u64, Vec<[f32; 3]>>) {
    let (layer, scene) = export_grid(BIN, dir, ext);
    (layer, simulated(BIN, dir, &scene))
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

#[test]
fn the_layer_holds_every_frame_as_the_simulation() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let (usda, want) = grid(tmp.path(), "usda");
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
    // The grid has texture coordinates and normals; its fragments rotate, so the
    // normals are declared in their place and sampled after the points.
    assert!(text.contains(
        "    normal3f[] normals (\n        interpolation = \"faceVarying\"\n    )\n    \
         texCoord2f[] primvars:st = ["
    ));
    assert!(
        text.contains("    }\n    normal3f[] normals.timeSamples = {\n        0: [(0, 0, 1), ")
    );
    assert_eq!(
        line("    texCoord2f[] primvars:st = [")
            .split("), (")
            .count(),
        600
    );
    assert!(text.contains("] (\n        interpolation = \"faceVarying\"\n    )\n"));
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
fn usd_core_reads_both_layers() {
    let Some(python) = reader("EXPLODER_USD_PYTHON") else {
        return;
    };
    for ext in ["usda", "usdc"] {
        let tmp = tempfile::tempdir().expect("a temporary folder");
        let (layer, want) = grid(tmp.path(), ext);
        run_reader(&python, PXR_CHECK, &[&layer, &want_json(tmp.path(), &want)]);
    }
}

/// Blender's importer turns the Y-up stage Z-up with the object's transform (+90° about
/// x), keeps the points as the mesh's vertices and plays `points` through a Mesh
/// Sequence Cache modifier, time code k at frame k; the look keeps its UV set `st` and the
/// checker material reads the texture copied beside the layer.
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
assert [u.name for u in o.data.uv_layers] == ["st"], list(o.data.uv_layers)
nodes = bpy.data.materials["checker"].node_tree.nodes
images = [n.image.filepath for n in nodes if n.type == "TEX_IMAGE" and n.image]
assert len(images) == 1 and images[0].endswith("/grid_0.png"), images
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
fn blender_imports_both_layers() {
    let Some(python) = reader("EXPLODER_BPY_PYTHON") else {
        return;
    };
    for ext in ["usda", "usdc"] {
        let tmp = tempfile::tempdir().expect("a temporary folder");
        let (layer, want) = grid(tmp.path(), ext);
        run_reader(
            &python,
            BLENDER_CHECK,
            &[&layer, &want_json(tmp.path(), &want)],
        );
    }
}

#[test]
fn a_stopped_export_leaves_nothing_behind() {
    for ext in ["usda", "usdc"] {
        let tmp = tempfile::tempdir().expect("a temporary folder");
        let dir = tmp.path().join("out");
        let o = interrupted_debris_export(BIN, &dir.join(format!("debris.{ext}")));
        assert_eq!(o.status.code(), Some(130), "{}", text(&o));
        assert!(
            String::from_utf8_lossy(&o.stderr).contains("stopped by SIGINT: nothing written"),
            "{}",
            text(&o)
        );
        let empty: [&str; 0] = [];
        assert_eq!(listing(&dir), empty, "no layer, texture or temporary file");
    }
}
