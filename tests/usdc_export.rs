//! `exploder export -o FILE.usdc` (binary USD, our own crate-file writer) end to end: the
//! file's bytes (version, table of contents, each frame's points as an uncompressed
//! array equal to `simulate --dump-obj`'s), the same stage as the text layer through
//! Pixar's `usd-core` (`Sdf.Layer.ExportToString` of both), rotating fragments'
//! time-sampled normals, frame-range chunks, and the refusals. `tests/usd_export.rs`
//! runs `usd-core` and Blender's importer on both layers.
#![allow(missing_docs)]

use exploder_tests::cli::assert_usage_error;
use exploder_tests::files::listing;
use exploder_tests::point_cache::{FRAGMENTS, grid_scene};
use exploder_tests::usd::{FRAMES, exploder, export, export_grid, reader, run_reader, simulated};

const BIN: &str = env!("CARGO_BIN_EXE_exploder-e2e");

fn u64_at(bytes: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(bytes[at..at + 8].try_into().expect("8 bytes"))
}

#[test]
fn the_crate_file_holds_each_frame_as_an_array_and_its_tables_at_the_end() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let (usdc, scene) = export_grid(BIN, tmp.path(), "usdc");
    let bytes = std::fs::read(&usdc).expect("the layer reads");
    assert_eq!(&bytes[..8], b"PXR-USDC");
    assert_eq!(
        bytes[8..16],
        [0, 8, 0, 0, 0, 0, 0, 0],
        "crate version 0.8.0"
    );
    // The table of contents ends the file: six sections, each 16 name bytes, start, size.
    let toc = u64_at(&bytes, 16) as usize;
    assert_eq!(u64_at(&bytes, toc), 6);
    assert_eq!(bytes.len(), toc + 8 + 6 * 32);
    let names = ["TOKENS", "STRINGS", "FIELDS", "FIELDSETS", "PATHS", "SPECS"];
    let mut end = None;
    for (k, name) in names.iter().enumerate() {
        let at = toc + 8 + 32 * k;
        let mut field = [0u8; 16];
        field[..name.len()].copy_from_slice(name.as_bytes());
        assert_eq!(bytes[at..at + 16], field);
        let (start, size) = (u64_at(&bytes, at + 16), u64_at(&bytes, at + 24));
        if let Some(end) = end {
            assert_eq!(start, end, "{name} follows the previous section");
        }
        end = Some(start + size);
    }
    assert_eq!(
        end,
        Some(toc as u64),
        "the sections end at the table of contents"
    );
    // Literal-only LZ4 keeps the tokens readable.
    let tokens = &bytes[u64_at(&bytes, toc + 24) as usize..];
    let has = |t: &[u8]| tokens.windows(t.len()).any(|w| w == t);
    assert!(has(b"\0points\0") && has(b"\0normals\0") && has(b"\0checker\0"));
    // Each checked frame: its 600 points, uncompressed, after their count.
    for (k, points) in simulated(BIN, tmp.path(), &scene) {
        let mut want = (3 * FRAGMENTS as u64).to_le_bytes().to_vec();
        want.extend(points.iter().flatten().flat_map(|c| c.to_le_bytes()));
        let found = bytes.windows(want.len()).filter(|w| *w == want).count();
        assert_eq!(found, 1, "frame {k}'s points, once");
    }
    // Points and normals: 12 bytes each per corner and frame, beside the tables.
    let samples = 2 * 12 * 3 * FRAGMENTS * FRAMES as usize;
    assert!(
        bytes.len() > samples && bytes.len() < samples + 40_000,
        "{}",
        bytes.len()
    );
}

/// Prints `ok` when both layers export to the same text through `usd-core`.
const SAME_STAGE: &str = r#"
import sys
from pxr import Sdf
a = Sdf.Layer.FindOrOpen(sys.argv[1]).ExportToString()
b = Sdf.Layer.FindOrOpen(sys.argv[2]).ExportToString()
assert a == b, [(x, y) for x, y in zip(a.splitlines(), b.splitlines()) if x != y][:3]
assert "normals.timeSamples" in a and "def GeomSubset" in a and "grid_0.png" in a
print("ok")
"#;

#[test]
fn usd_core_reads_the_same_stage_from_the_crate_file_and_the_text_layer() {
    let Some(python) = reader("EXPLODER_USD_PYTHON") else {
        return;
    };
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let scene = grid_scene(tmp.path());
    let (usda, usdc) = (
        tmp.path().join("a/grid.usda"),
        tmp.path().join("c/grid.usdc"),
    );
    export(BIN, &scene, &usda, &[]);
    export(BIN, &scene, &usdc, &[]);
    run_reader(&python, SAME_STAGE, &[&usdc, &usda]);
}

/// Rigid rotation keeps each normal's unit length and its dot products with its
/// triangle's edges and their cross product: the normals at the last frame must have
/// the rest normals' (frame 0: the source's `vn 0 0 1`) against the turned triangle.
const TURNED_NORMALS: &str = r#"
import sys
from pxr import Gf, Usd, UsdGeom
stage = Usd.Stage.Open(sys.argv[1])
mesh = UsdGeom.Mesh(stage.GetDefaultPrim())
points, normals = mesh.GetPointsAttr(), mesh.GetNormalsAttr()
assert mesh.GetNormalsInterpolation() == "faceVarying"
assert normals.GetTimeSamples() == points.GetTimeSamples() == [float(k) for k in range(12)]
p0, n0 = points.Get(0), normals.Get(0)
p1, n1 = points.Get(11), normals.Get(11)
assert all(tuple(n) == (0, 0, 1) for n in n0)
turned = 0
for i in range(len(p0) // 3):
    e0 = [p0[3 * i + 1] - p0[3 * i], p0[3 * i + 2] - p0[3 * i]]
    e1 = [p1[3 * i + 1] - p1[3 * i], p1[3 * i + 2] - p1[3 * i]]
    e0.append(Gf.Cross(e0[0], e0[1]))
    e1.append(Gf.Cross(e1[0], e1[1]))
    for j in range(3):
        a, b = n0[3 * i + j], n1[3 * i + j]
        assert abs(b.GetLength() - 1) < 1e-6, b
        for x, y in zip(e0, e1):
            assert abs(Gf.Dot(a, x) - Gf.Dot(b, y)) < 1e-5, (i, j)
        turned += Gf.Dot(a, b) < 0.9999
assert turned > 300, turned
print("ok")
"#;

#[test]
fn rotating_fragments_normals_are_their_rest_normals_turned_in_both_layers() {
    let Some(python) = reader("EXPLODER_USD_PYTHON") else {
        return;
    };
    for ext in ["usdc", "usda"] {
        let tmp = tempfile::tempdir().expect("a temporary folder");
        let (layer, _) = export_grid(BIN, tmp.path(), ext);
        run_reader(&python, TURNED_NORMALS, &[&layer]);
    }
}

/// Prints `ok` when the chunks' samples (argv[2:]) are the whole export's (argv[1]), and
/// together all of them.
const CHUNKS: &str = r#"
import sys
from pxr import Usd, UsdGeom
def attrs(path):
    stage = Usd.Stage.Open(path)
    mesh = UsdGeom.Mesh(stage.GetDefaultPrim())
    return stage, mesh.GetPointsAttr(), mesh.GetNormalsAttr()
_, points, normals = attrs(sys.argv[1])
seen = []
for path in sys.argv[2:]:
    stage, p, n = attrs(path)
    times = p.GetTimeSamples()
    assert stage.GetStartTimeCode() == times[0] and stage.GetEndTimeCode() == times[-1]
    for t in times:
        assert p.Get(t) == points.Get(t) and n.Get(t) == normals.Get(t), t
    seen += times
assert seen == points.GetTimeSamples(), seen
print("ok")
"#;

#[test]
fn frame_range_chunks_are_the_whole_export() {
    let Some(python) = reader("EXPLODER_USD_PYTHON") else {
        return;
    };
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let (whole, scene) = export_grid(BIN, tmp.path(), "usdc");
    let (a, b) = (tmp.path().join("a.usdc"), tmp.path().join("b.usd"));
    export(BIN, &scene, &a, &["--start-frame", "0", "--end-frame", "6"]);
    export(
        BIN,
        &scene,
        &b,
        &["--start-frame", "7", "--end-frame", "11"],
    );
    run_reader(&python, CHUNKS, &[&whole, &a, &b]);
}

#[test]
fn usdz_misnamed_oversized_and_existing_layers_are_refused() {
    let tmp = tempfile::tempdir().expect("a temporary folder");
    let scene = grid_scene(tmp.path());
    let dir = tmp.path().join("out");
    std::fs::create_dir(&dir).expect("a folder");
    let usdc = dir.join("x.usdc");
    std::fs::write(&usdc, b"mine").expect("a file");
    let p = usdc.display().to_string();
    let cases: [(Vec<&str>, &str); 6] = [
        (vec!["-o", &p], "x.usdc: already exists; pass --overwrite"),
        (
            vec!["-o", "y.usdz"],
            "-o y.usdz: USDZ packages (.usdz) are not written; write a crate file with \
             -o FILE.usdc",
        ),
        (
            vec!["--format", "usd", "-o", "y.usda"],
            "-o y.usda: the file name must end in .usd or .usdc (--format usd)",
        ),
        (
            vec!["--format", "usda", "-o", "y.usdc"],
            "-o y.usdc: the file name must end in .usda (--format usda)",
        ),
        (
            vec!["-o", "y.usdc", "--thickness", "0.1"],
            "--thickness: the USD export holds flat triangles",
        ),
        // 600 points × 4000 frames × 24 bytes (points and normals) is past 1 MiB.
        (
            vec!["-o", "y.usdc", "--frames", "4000", "--max-size", "1"],
            "× 4000 frames), more than --max-size 1 MiB",
        ),
    ];
    for (extra, needle) in cases {
        let mut a = vec!["export", &scene, "--engine", "cpu"];
        a.extend(extra);
        assert_usage_error(&exploder(BIN, &a), needle);
    }
    assert_eq!(std::fs::read(&usdc).expect("kept"), b"mine");
    export(BIN, &scene, &usdc, &["--overwrite"]);
    let usd = dir.join("y.usd");
    export(BIN, &scene, &usd, &["--overwrite"]);
    for layer in [&usdc, &usd] {
        let bytes = std::fs::read(layer).expect("the layer");
        assert_eq!(&bytes[..16], b"PXR-USDC\0\x08\0\0\0\0\0\0");
    }
    assert_eq!(listing(&dir), ["x.usdc", "x_0.png", "y.usd", "y_0.png"]);
}
