//! `exploder export SCENE -o FILE.usdc` (or `.usd`, `--format usd`): the stage of the
//! text layer ([`super::usda`], the same [`Plan`]) as a binary crate file written by our
//! own streaming writer (docs/decisions.md, "USD (issue 25)").
//!
//! The crate format lets values sit anywhere before the tables that point at them, so
//! the file streams: the bootstrap (its table-of-contents offset patched at the end),
//! the values known before simulating, then each frame's `points` (and, when fragments
//! rotate, `normals`) as an uncompressed array at the offset the writer has reached as
//! the engine reaches the frame; at the end the time samples (times and one 8-byte
//! reference per frame), the specs' tables and the table of contents. Memory holds one
//! frame's array and 8 bytes per frame and attribute.

use std::io::{self, Write};

use exploder_engine::Engine;
use exploder_render::frame_loop::Interrupt;

use super::files::Pending;
use super::usda::{Plan, turned_normals};
use super::usdc_crate::{Crate, PathId, ROOT, Rep};
use super::usdc_prim::{Prim, define};
use super::{ExportError, each_frame};

/// Bytes of one point in one frame's array.
pub const POINT_BYTES: u64 = 12;

/// The attributes whose specs wait for the samples.
struct Sampled {
    mesh: Prim,
    points: PathId,
    /// `normals`, when the fragments rotate.
    normals: Option<PathId>,
}

/// Writes the crate layer of `plan` to `file`, simulating with `engine` up to the end
/// of its range.
pub fn write(
    plan: &Plan,
    engine: &mut Engine,
    file: &mut Pending,
    steps: impl Fn(u64) -> u64,
    interrupt: &Interrupt,
) -> Result<(), ExportError> {
    let mut c = Crate::new("explosion");
    let sampled = file.append(|w| -> io::Result<Sampled> {
        c.bootstrap(w)?;
        head(&mut c, w, plan)
    })?;
    let rest = plan.normal.filter(|_| sampled.normals.is_some());
    let (mut points, mut normals) = (Vec::new(), Vec::new());
    let mut buf = Vec::new();
    let range = plan.range.clone();
    let wanted = |k: u64| range.contains(&k);
    each_frame(engine, range.end, steps, interrupt, wanted, |_, frags| {
        file.append(|w| -> io::Result<()> {
            let corners = (0..frags.len()).flat_map(|i| frags.vertices(i));
            let n = 3 * frags.len();
            points.push(c.vec_array(w, n, corners.map(|v| v.to_array()), &mut buf)?);
            if let Some(rest) = rest {
                let turned = turned_normals(frags, rest).map(|v| v.to_array());
                normals.push(c.vec_array(w, n, turned, &mut buf)?);
            }
            Ok(())
        })
    })?;
    file.append(|w| tail(&mut c, w, plan, sampled, &points, &normals))
}

/// Describes everything known before simulating: the mesh's topology, `st`, its static
/// normals and its look; names `points` (and sampled `normals`) in their place.
fn head(c: &mut Crate, w: &mut impl Write, plan: &Plan) -> io::Result<Sampled> {
    let mut mesh = Prim::new(c, ROOT, "explosion");
    let n = plan.fragments;
    let mut buf = Vec::new();
    mesh.uniform(c, "doubleSided", "bool", Crate::bool(true));
    let counts = c.ints(w, (0..n).map(|_| 3))?;
    mesh.attr(c, "faceVertexCounts", "int[]", &[("default", counts)]);
    let indices = c.ints(w, (0..3 * n).map(|i| i as i32))?;
    mesh.attr(c, "faceVertexIndices", "int[]", &[("default", indices)]);
    let face_varying = c.token_value("faceVarying");
    let mut normals = None;
    if let Some(normal) = plan.normal {
        match plan.rotates {
            true => normals = Some(mesh.declare(c, "normals")),
            false => {
                let v = c.vec_array(w, 3 * n, normal.iter().copied(), &mut buf)?;
                let fields = [("default", v), ("interpolation", face_varying)];
                mesh.attr(c, "normals", "normal3f[]", &fields);
            }
        }
    }
    if let Some(uv) = plan.uv {
        // The look keeps glTF's convention (v down); USD's st has v up.
        let st = uv.iter().map(|[u, v]| [*u, 1.0 - v]);
        let v = c.vec_array(w, 3 * n, st, &mut buf)?;
        let fields = [("default", v), ("interpolation", face_varying)];
        mesh.attr(c, "primvars:st", "texCoord2f[]", &fields);
    }
    mesh.uniform_token(c, "subdivisionScheme", "none");
    super::usdc_look::write(c, w, &mut mesh, &plan.look)?;
    let points = mesh.declare(c, "points");
    Ok(Sampled {
        mesh,
        points,
        normals,
    })
}

/// Writes the samples' tables, the mesh's and the layer's specs, the sections and the
/// table of contents.
fn tail(
    c: &mut Crate,
    w: &mut (impl Write + io::Seek),
    plan: &Plan,
    s: Sampled,
    points: &[Rep],
    normals: &[Rep],
) -> io::Result<()> {
    let times: Vec<f64> = plan.range.clone().map(|k| k as f64).collect();
    let samples = c.time_samples(w, &times, points)?;
    define(c, s.points, "point3f[]", &[("timeSamples", samples)]);
    if let Some(path) = s.normals {
        let samples = c.time_samples(w, &times, normals)?;
        let face_varying = c.token_value("faceVarying");
        let fields = [("timeSamples", samples), ("interpolation", face_varying)];
        define(c, path, "normal3f[]", &fields);
    }
    s.mesh.close(c, w, "Mesh", &[])?;
    root(c, w, plan)?;
    c.finish(w)
}

/// The pseudo-root's spec: the layer's metadata, as the text layer's header.
fn root(c: &mut Crate, w: &mut impl Write, plan: &Plan) -> io::Result<()> {
    let (a, b) = (plan.range.start, plan.range.end.saturating_sub(1));
    // The double the text layer's `{fps}` reads as, so that both layers agree.
    let fps: f64 = plan.fps.to_string().parse().unwrap_or(f64::from(plan.fps));
    let doc = c.string(&plan.doc());
    let up = c.token_value("Y");
    let default = c.token_value("explosion");
    let mut fields = vec![("defaultPrim", default), ("documentation", doc)];
    for (name, v) in [
        ("endTimeCode", b as f64),
        ("framesPerSecond", fps),
        // Scene units are written as they are: one unit is one metre.
        ("metersPerUnit", 1.0),
        ("startTimeCode", a as f64),
        ("timeCodesPerSecond", fps),
    ] {
        fields.push((name, c.double(w, v)?));
    }
    fields.push(("upAxis", up));
    fields.push(("primChildren", c.token_vector(w, &["explosion".into()])?));
    c.spec(ROOT, super::usdc_crate::SpecType::PseudoRoot, &fields);
    Ok(())
}
