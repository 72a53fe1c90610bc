//! `exploder export SCENE -o FILE.usda`: the animation as a text USD layer written by
//! our own writer (docs/decisions.md, "USD (issue 25)"): one `Mesh` prim `explosion`
//! holding every fragment as a triangle, point `3i + j` = corner `j` of fragment `i`
//! (the point caches' order, as `--dump-obj` writes it), with `points` time-sampled at
//! every exported frame (time code `k` = frame `k`, `timeCodesPerSecond` = fps).
//!
//! Everything but the samples is known before simulating, so it is written first and
//! `points.timeSamples` comes last in the prim: each frame is appended as the engine
//! reaches it, and memory stays one frame's line whatever the frame count. The file is
//! written under a temporary name and renamed into place when complete, as the caches.
//! Rotating fragments' normals are declared in their place and their samples, kept in a
//! side file meanwhile, follow the points'.
//!
//! The [`Plan`] (what the stage holds) and [`run`] (the checks, files and report) are
//! shared with the binary layer ([`super::usdc`]), which writes the same stage.

use std::fmt::Write as _;
use std::io::Write;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;
use exploder_engine::Engine;
use exploder_render::frame_loop::Interrupt;
use exploder_sim::subdivide::Look;
use exploder_sim::{Fragments, LoadedScene};
use glam::Vec3;

use super::files::{Pending, refuse_existing};
use super::usda_look::UsdLook;
use super::{ExportArgs, ExportError, each_frame};
use crate::usage::UsageError;

/// Estimated bytes of one point in a sample, `(x, y, z), ` with shortest round-trip
/// floats (rarely longer); only `--max-size` uses it.
const POINT_TEXT: u64 = 44;

/// What the layer holds besides the points.
pub struct Plan<'a> {
    /// Fragments.
    pub fragments: usize,
    /// The frames exported (time codes).
    pub range: Range<u64>,
    /// Frames per second (`timeCodesPerSecond`).
    pub fps: f32,
    /// Face-varying texture coordinates, the look's (glTF's v down).
    pub uv: Option<&'a [[f32; 2]]>,
    /// Face-varying normals of the rest pose.
    pub normal: Option<&'a [[f32; 3]]>,
    /// Whether the fragments rotate: their normals then change every frame (the crate
    /// layer samples them, the text layer leaves them out).
    pub rotates: bool,
    /// The materials and their subsets.
    pub look: UsdLook,
}

impl<'a> Plan<'a> {
    /// The plan of the layer at `path` for `fragments` of `look`, which `rotate` or not.
    pub fn new(
        path: &Path,
        look: Option<&'a Look>,
        fragments: usize,
        rotates: bool,
        range: Range<u64>,
        fps: f32,
    ) -> Plan<'a> {
        let corners = 3 * fragments;
        let uv = look
            .and_then(|l| l.uv.as_ref())
            .filter(|v| v.len() == corners)
            .map(Vec::as_slice);
        let normal = look
            .and_then(|l| l.normal.as_ref())
            .filter(|v| v.len() == corners)
            .map(Vec::as_slice);
        Plan {
            fragments,
            range,
            fps,
            uv,
            normal,
            rotates,
            look: UsdLook::plan(path, look, fragments, uv.is_some()),
        }
    }

    /// The normals written once: none when the fragments rotate.
    fn static_normals(&self) -> Option<&'a [[f32; 3]]> {
        self.normal.filter(|_| !self.rotates)
    }

    /// The rest normals that are turned and sampled every frame: the fragments rotate.
    pub fn sampled_normals(&self) -> Option<&'a [[f32; 3]]> {
        self.normal.filter(|_| self.rotates)
    }

    /// The layer's `doc`.
    pub fn doc(&self) -> String {
        format!(
            "exploder export: {} fragments, point 3i+j = corner j of fragment i",
            self.fragments
        )
    }

    /// About how many bytes the layer takes, text or `binary`.
    pub fn estimated_len(&self, binary: bool) -> u64 {
        let corners = 3 * self.fragments as u64;
        let frames = self.range.end - self.range.start;
        let per_corner = 16 + if self.uv.is_some() { 32 } else { 0 } + 48;
        let per_point = match binary {
            false => POINT_TEXT,
            true => super::usdc::POINT_BYTES,
        };
        let per_point = match self.sampled_normals() {
            Some(_) => 2 * per_point,
            None => per_point,
        };
        corners
            .saturating_mul(per_point)
            .saturating_mul(frames)
            .saturating_add(corners * per_corner + 4096)
            .saturating_add(self.look.estimated_len())
    }

    /// Writes the layer's header and the prim up to the opening of `points.timeSamples`.
    pub fn write_head(&self, w: &mut impl Write) -> std::io::Result<()> {
        let (a, b) = (self.range.start, self.range.end.saturating_sub(1));
        let fps = self.fps;
        writeln!(w, "#usda 1.0")?;
        writeln!(w, "(")?;
        writeln!(w, "    defaultPrim = \"explosion\"")?;
        writeln!(w, "    doc = \"{}\"", self.doc())?;
        writeln!(w, "    endTimeCode = {b}")?;
        writeln!(w, "    framesPerSecond = {fps}")?;
        // Scene units are written as they are: one unit is one metre.
        writeln!(w, "    metersPerUnit = 1")?;
        writeln!(w, "    startTimeCode = {a}")?;
        writeln!(w, "    timeCodesPerSecond = {fps}")?;
        writeln!(w, "    upAxis = \"Y\"")?;
        writeln!(w, ")\n")?;
        writeln!(w, "def Mesh \"explosion\"\n{{")?;
        writeln!(w, "    uniform bool doubleSided = true")?;
        let n = self.fragments;
        write_list(w, "    int[] faceVertexCounts", (0..n).map(|_| "3"))?;
        writeln!(w)?;
        write_list(w, "    int[] faceVertexIndices", 0..3 * n)?;
        writeln!(w)?;
        if let Some(normal) = self.static_normals() {
            let items = normal.iter().map(|[x, y, z]| format!("({x}, {y}, {z})"));
            write_list(w, "    normal3f[] normals", items)?;
            writeln!(w, "{FACE_VARYING}")?;
        }
        if self.sampled_normals().is_some() {
            // Declared in its place; its samples follow the points'.
            writeln!(w, "    normal3f[] normals{FACE_VARYING}")?;
        }
        if let Some(uv) = self.uv {
            // The look keeps glTF's convention (v down); USD's st has v up.
            let items = uv.iter().map(|[u, v]| format!("({u}, {})", 1.0 - v));
            write_list(w, "    texCoord2f[] primvars:st", items)?;
            writeln!(w, "{FACE_VARYING}")?;
        }
        writeln!(w, "    uniform token subdivisionScheme = \"none\"")?;
        self.look.write(w)?;
        writeln!(w, "    point3f[] points.timeSamples = {{")
    }
}

/// The metadata of a face-varying primvar, after its value on the same line.
const FACE_VARYING: &str = " (\n        interpolation = \"faceVarying\"\n    )";

/// Writes `name = [a, b, …]` on one line, without its end.
fn write_list<T: std::fmt::Display>(
    w: &mut impl Write,
    name: &str,
    items: impl Iterator<Item = T>,
) -> std::io::Result<()> {
    write!(w, "{name} = [")?;
    for (k, item) in items.enumerate() {
        match k {
            0 => write!(w, "{item}")?,
            _ => write!(w, ", {item}")?,
        }
    }
    write!(w, "]")
}

/// Formats time code `k`'s sample of every fragment's corners into `line` (replacing
/// it): `        k: [(x, y, z), …],` with shortest round-trip f32 (exact when read).
pub fn encode_sample(k: u64, frags: &Fragments, line: &mut String) {
    let corners = (0..frags.len()).flat_map(|i| frags.vertices(i));
    encode_vectors(k, corners, line);
}

/// Formats time code `k`'s sample of `v` into `line` (replacing it).
fn encode_vectors(k: u64, v: impl Iterator<Item = Vec3>, line: &mut String) {
    line.clear();
    let _ = write!(line, "        {k}: [");
    for (n, v) in v.enumerate() {
        let sep = if n == 0 { "" } else { ", " };
        let _ = write!(line, "{sep}({}, {}, {})", v.x, v.y, v.z);
    }
    line.push_str("],\n");
}

/// Each corner's rest normal turned by its fragment's orientation `R(q̂)`, renormalised
/// (the engine's rotation of the flat normal, applied to the source's corner normals).
pub fn turned_normals<'a>(
    frags: &'a Fragments,
    rest: &'a [[f32; 3]],
) -> impl Iterator<Item = Vec3> + 'a {
    (0..frags.len()).flat_map(move |i| {
        let q = frags.orientation(i).normalize();
        (0..3).map(move |j| (q * Vec3::from(rest[3 * i + j])).normalize_or_zero())
    })
}

/// The end of the samples, the prim and the layer.
pub const TAIL: &str = "    }\n}\n";

/// Writes the USD layer `path`: text, or a crate file when `binary`.
pub fn run(args: &ExportArgs, path: &Path, binary: bool) -> anyhow::Result<()> {
    let start = Instant::now();
    let interrupt = Interrupt::install().context("cannot install the signal handlers")?;
    if args.thickness.is_some_and(|t| t > 0.0) {
        return Err(UsageError(
            "--thickness: the USD export holds flat triangles, one point per corner; \
             pass --thickness 0 or export glTF for prisms"
                .into(),
        )
        .into());
    }
    let loaded = LoadedScene::load(&args.scene)?;
    let (fps, range) =
        args.timing
            .resolve(&loaded.scene, &args.range, args.max_frames, "export")?;
    refuse_existing(std::iter::once(path), args.existing())
        .map_err(crate::render_cmd::loop_error)?;
    let built = loaded.build_with(&args.load.options())?;
    let frags = &built.simulation.fragments;
    let plan = Plan::new(
        path,
        built.look.as_deref(),
        frags.len(),
        frags.rotates(),
        range.clone(),
        fps,
    );
    let n = frags.len() as u64;
    let frames = range.end - range.start;
    let bytes = plan.estimated_len(binary);
    let limit = args.max_size_mib(true);
    if bytes > limit.saturating_mul(1 << 20) {
        return Err(ExportError::TooLarge {
            bytes,
            limit_mib: limit,
            fragments: n,
            frames,
        }
        .into());
    }
    let outputs = std::iter::once(path).chain(plan.look.textures.iter().map(PathBuf::as_path));
    refuse_existing(outputs, args.existing()).map_err(crate::render_cmd::loop_error)?;
    let mut file = Pending::create(path)?;
    let textures = copy_textures(&plan.look)?;
    let scene_thickness = loaded.scene.render.as_ref().map_or(0.0, |r| r.thickness);
    if args.thickness.is_none() && scene_thickness > 0.0 {
        // Only once the export starts, so that an error is the first line on stderr.
        eprintln!(
            "note: [render] thickness = {scene_thickness} is not exported: the USD mesh \
             holds flat triangles"
        );
    }
    let mut engine = args.engine.open(&args.backend, &built.simulation)?;
    let steps = |k: u64| loaded.scene.steps_until(k as f32 / fps);
    match binary {
        true => super::usdc::write(&plan, &mut engine, &mut file, steps, &interrupt)?,
        false => write_text(&plan, path, &mut engine, &mut file, steps, &interrupt)?,
    }
    finish(file, textures)?;
    report(path, &plan, &engine, start, binary);
    if !built.simulation.colliders().is_empty() {
        outln!(
            "colliders   {} (not in the layer: it holds the fragments only)",
            built.simulation.colliders().len()
        );
    }
    Ok(())
}

/// Opens the textures' files under their temporary names and writes their bytes.
fn copy_textures(look: &UsdLook) -> Result<Vec<Pending>, ExportError> {
    let mut textures = look
        .textures
        .iter()
        .map(|p| Pending::create(p))
        .collect::<Result<Vec<_>, _>>()?;
    for (k, t) in textures.iter_mut().enumerate() {
        t.append(|w| w.write_all(look.texture(k)))?;
    }
    Ok(textures)
}

/// Flushes every file, then renames them into place, the layer last: a write that fails
/// (a full disk) leaves none of them behind.
fn finish(mut file: Pending, mut textures: Vec<Pending>) -> Result<(), ExportError> {
    for t in &mut textures {
        t.flush()?;
    }
    file.flush()?;
    for t in textures {
        t.finish()?;
    }
    file.finish()
}

/// Writes the text layer of `plan` to `file`, simulating with `engine`. Rotating
/// fragments' normal samples wait in a side file beside `path` (removed when dropped),
/// appended after the points' samples: memory stays one frame's line.
fn write_text(
    plan: &Plan,
    path: &Path,
    engine: &mut Engine,
    file: &mut Pending,
    steps: impl Fn(u64) -> u64,
    interrupt: &Interrupt,
) -> Result<(), ExportError> {
    file.append(|w| plan.write_head(w))?;
    let side = match plan.sampled_normals() {
        Some(rest) => Some((Pending::create(&path.with_extension("normals"))?, rest)),
        None => None,
    };
    let side = stream(engine, file, side, plan.range.clone(), steps, interrupt)?;
    if let Some(side) = side {
        file.append(|w| w.write_all(b"    }\n    normal3f[] normals.timeSamples = {\n"))?;
        file.append_from(side)?;
    }
    file.append(|w| w.write_all(TAIL.as_bytes()))
}

/// Advances `engine` frame by frame up to the end of `range`, appending each frame of
/// `range` to the samples as it is reached, and its turned normals to `side`'s file.
fn stream(
    engine: &mut Engine,
    file: &mut Pending,
    mut side: Option<(Pending, &[[f32; 3]])>,
    range: Range<u64>,
    steps: impl Fn(u64) -> u64,
    interrupt: &Interrupt,
) -> Result<Option<Pending>, ExportError> {
    let mut line = String::new();
    let wanted = |k: u64| range.contains(&k);
    each_frame(engine, range.end, steps, interrupt, wanted, |k, frags| {
        encode_sample(k, frags, &mut line);
        file.append(|w| w.write_all(line.as_bytes()))?;
        if let Some((normals, rest)) = &mut side {
            encode_vectors(k, turned_normals(frags, rest), &mut line);
            normals.append(|w| w.write_all(line.as_bytes()))?;
        }
        Ok(())
    })?;
    Ok(side.map(|s| s.0))
}

/// Prints what was written.
fn report(path: &Path, plan: &Plan, engine: &Engine, start: Instant, binary: bool) {
    let n = plan.fragments;
    let (a, b) = (plan.range.start, plan.range.end - 1);
    outln!(
        "exported    {n} fragments ({} points) × {} frames (frames {a}..={b}, t = {} … {} s) \
         to {} ({})",
        3 * n,
        b - a + 1,
        a as f32 / plan.fps,
        b as f32 / plan.fps,
        path.display(),
        if binary { "USDC" } else { "USDA" },
    );
    let mut extra = Vec::new();
    if plan.uv.is_some() {
        extra.push("st");
    }
    match (plan.normal.is_some(), plan.rotates) {
        (true, false) => extra.push("normals"),
        (true, true) => extra.push("normals (time-sampled)"),
        _ => {}
    }
    let extra = match extra.is_empty() {
        true => String::new(),
        false => format!(", face-varying {}", extra.join(" and ")),
    };
    let size = std::fs::metadata(path).map_or(0, |m| m.len());
    outln!(
        "layer       Mesh /explosion, points at time codes {a}..={b}{extra}; {:.1} MiB",
        size as f64 / (1u64 << 20) as f64
    );
    if plan.look.materials() > 0 {
        let t = plan.look.textures.len();
        outln!(
            "materials   {} (UsdPreviewSurface, bound by GeomSubset) and {t} texture{} \
             beside it",
            plan.look.materials(),
            if t == 1 { "" } else { "s" }
        );
    }
    outln!("engine      {}", engine.name());
    outln!("wall time   {:.2} s", start.elapsed().as_secs_f64());
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    #[test]
    fn the_head_opens_the_samples_after_everything_known_up_front() {
        let uv = [[0.0, 0.25], [1.0, 0.0], [0.5, 1.0]];
        let plan = Plan {
            fragments: 1,
            range: 3..8,
            fps: 24.0,
            uv: Some(&uv),
            normal: None,
            rotates: false,
            look: UsdLook::default(),
        };
        let mut out = Vec::new();
        plan.write_head(&mut out).unwrap();
        let text = String::from_utf8(out).unwrap();
        let want = "#usda 1.0\n(\n    defaultPrim = \"explosion\"\n    doc = \"exploder \
                    export: 1 fragments, point 3i+j = corner j of fragment i\"\n    \
                    endTimeCode = 7\n    framesPerSecond = 24\n    metersPerUnit = 1\n    \
                    startTimeCode = 3\n    timeCodesPerSecond = 24\n    upAxis = \"Y\"\n)\n\n\
                    def Mesh \"explosion\"\n{\n    uniform bool doubleSided = true\n    \
                    int[] faceVertexCounts = [3]\n    int[] faceVertexIndices = [0, 1, 2]\n    \
                    texCoord2f[] primvars:st = [(0, 0.75), (1, 1), (0.5, 0)] (\n        \
                    interpolation = \"faceVarying\"\n    )\n    uniform token \
                    subdivisionScheme = \"none\"\n    point3f[] points.timeSamples = {\n";
        assert_eq!(text, want);
    }
}
