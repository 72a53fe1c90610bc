//! `exploder export SCENE -o FILE.pc2|FILE.mdd`: the fragments' corners at every frame
//! as a point cache ([`super::cache_layout`]), streamed frame by frame as the engine
//! reaches it (frame `k` at step `steps_until(k / fps)`, as the glTF export and `render`
//! step), through one buffered writer: memory stays one frame's block, whatever the
//! frame count. The base mesh goes beside it ([`super::base_mesh`]).
//!
//! As for glTF: the size is checked against `--max-size` before anything is
//! simulated, every output is opened under a temporary name first (an unwritable path
//! fails at once) and all are renamed into place only when the cache is complete.

use std::ops::Range;
use std::path::Path;
use std::time::Instant;

use anyhow::Context as _;
use exploder_engine::Engine;
use exploder_render::frame_loop::Interrupt;
use exploder_sim::LoadedScene;

use super::base_mesh::BaseMesh;
use super::cache_layout::{POINT_BYTES, encode_frame, header, header_len};
use super::files::{Pending, refuse_existing};
use super::format::CacheKind;
use super::{ExportArgs, ExportError, each_frame};
use crate::usage::UsageError;

/// Writes the point cache `path` of `kind` and its base mesh.
pub fn run(args: &ExportArgs, kind: CacheKind, path: &Path) -> anyhow::Result<()> {
    let start = Instant::now();
    let interrupt = Interrupt::install().context("cannot install the signal handlers")?;
    if args.thickness.is_some_and(|t| t > 0.0) {
        return Err(UsageError(format!(
            "--thickness: a point cache ({}) holds flat triangles, one point per corner; \
             pass --thickness 0 or export glTF for prisms",
            kind.ext()
        ))
        .into());
    }
    let loaded = LoadedScene::load(&args.scene)?;
    let (fps, range) =
        args.timing
            .resolve(&loaded.scene, &args.range, args.max_frames, "export")?;
    let (obj, mtl) = (path.with_extension("obj"), path.with_extension("mtl"));
    let early = [path, obj.as_path(), mtl.as_path()];
    refuse_existing(early.into_iter(), args.existing()).map_err(crate::render_cmd::loop_error)?;
    let built = loaded.build_with(&args.load.options())?;
    let frags = &built.simulation.fragments;
    let base = BaseMesh::plan(path, built.look.as_deref(), frags.len());
    refuse_existing(base.paths(), args.existing()).map_err(crate::render_cmd::loop_error)?;
    let n = frags.len() as u64;
    let frames = range.end - range.start;
    let head = header(kind, 3 * n, range.clone(), fps).ok_or_else(|| {
        UsageError(format!(
            "{}: {} points × {frames} frames do not fit the format's 32-bit counts",
            path.display(),
            3 * n
        ))
    })?;
    let cache_bytes = check_size(args, kind, (n, frames), &base)?;
    let mut files = Files::create(path, &base)?;
    let scene_thickness = loaded.scene.render.as_ref().map_or(0.0, |r| r.thickness);
    if args.thickness.is_none() && scene_thickness > 0.0 {
        // Only once the export starts, so that an error is the first line on stderr.
        eprintln!(
            "note: [render] thickness = {scene_thickness} is not exported: a point cache \
             holds flat triangles"
        );
    }
    files
        .cache
        .append(|w| std::io::Write::write_all(w, &head))?;
    let mut engine = args.engine.open(&args.backend, &built.simulation)?;
    let steps = |k: u64| loaded.scene.steps_until(k as f32 / fps);
    stream(
        &mut engine,
        kind,
        &mut files,
        &base,
        range.clone(),
        steps,
        &interrupt,
    )?;
    files.finish()?;
    report(
        kind,
        path,
        &base,
        (n, range),
        fps,
        cache_bytes,
        &engine,
        start,
    );
    if !built.simulation.colliders().is_empty() {
        outln!(
            "colliders   {} (not in the cache: it holds the fragments' corners only)",
            built.simulation.colliders().len()
        );
    }
    Ok(())
}

/// The cache's bytes, after checking them plus the base mesh's estimate against
/// `--max-size` for `n` fragments × `frames` frames.
fn check_size(
    args: &ExportArgs,
    kind: CacheKind,
    (n, frames): (u64, u64),
    base: &BaseMesh,
) -> Result<u64, ExportError> {
    let cache_bytes = (3 * POINT_BYTES)
        .checked_mul(n)
        .and_then(|b| b.checked_mul(frames))
        .and_then(|b| b.checked_add(header_len(kind, frames)));
    let bytes = cache_bytes.and_then(|b| b.checked_add(base.estimated_len()));
    let limit = args.max_size_mib(true);
    match (cache_bytes, bytes) {
        (Some(cache_bytes), Some(bytes)) if bytes <= limit.saturating_mul(1 << 20) => {
            Ok(cache_bytes)
        }
        (_, bytes) => Err(ExportError::TooLarge {
            bytes: bytes.unwrap_or(u64::MAX),
            limit_mib: limit,
            fragments: n,
            frames,
        }),
    }
}

/// The outputs under their temporary names: the cache, then the base mesh's files.
struct Files {
    cache: Pending,
    obj: Pending,
    mtl: Pending,
    textures: Vec<Pending>,
}

impl Files {
    /// Opens every output and writes the MTL and the textures, known before simulating.
    fn create(path: &Path, base: &BaseMesh) -> Result<Files, ExportError> {
        let mut files = Files {
            cache: Pending::create(path)?,
            obj: Pending::create(&base.obj)?,
            mtl: Pending::create(&base.mtl)?,
            textures: base
                .textures
                .iter()
                .map(|p| Pending::create(p))
                .collect::<Result<_, _>>()?,
        };
        files.mtl.append(|w| base.write_mtl(w))?;
        for (k, t) in files.textures.iter_mut().enumerate() {
            t.append(|w| std::io::Write::write_all(w, base.texture(k)))?;
        }
        Ok(files)
    }

    /// Flushes every file, then renames them into place, the cache last: a write that
    /// fails (a full disk) leaves none of them behind.
    fn finish(mut self) -> Result<(), ExportError> {
        for t in &mut self.textures {
            t.flush()?;
        }
        self.mtl.flush()?;
        self.obj.flush()?;
        self.cache.flush()?;
        for t in self.textures {
            t.finish()?;
        }
        self.mtl.finish()?;
        self.obj.finish()?;
        self.cache.finish()
    }
}

/// Advances `engine` frame by frame up to the end of `range`, writing the base mesh at
/// frame 0 and each frame of `range` to the cache as it is reached.
fn stream(
    engine: &mut Engine,
    kind: CacheKind,
    files: &mut Files,
    base: &BaseMesh,
    range: Range<u64>,
    steps: impl Fn(u64) -> u64,
    interrupt: &Interrupt,
) -> Result<(), ExportError> {
    let mut block = Vec::new();
    let wanted = |k: u64| k == 0 || range.contains(&k);
    each_frame(engine, range.end, steps, interrupt, wanted, |k, frags| {
        if k == 0 {
            files.obj.append(|w| base.write_obj(w, frags))?;
        }
        if range.contains(&k) {
            encode_frame(kind, frags, &mut block);
            files
                .cache
                .append(|w| std::io::Write::write_all(w, &block))?;
        }
        Ok(())
    })
}

/// Prints what was written.
#[allow(clippy::too_many_arguments)]
fn report(
    kind: CacheKind,
    path: &Path,
    base: &BaseMesh,
    (n, range): (u64, Range<u64>),
    fps: f32,
    bytes: u64,
    engine: &Engine,
    start: Instant,
) {
    let frames = range.end - range.start;
    let (a, b) = (range.start, range.end - 1);
    outln!(
        "exported    {n} fragments ({} points) × {frames} frames (frames {a}..={b}, \
         t = {} … {} s) to {} ({})",
        3 * n,
        a as f32 / fps,
        b as f32 / fps,
        path.display(),
        kind.ext().to_uppercase(),
    );
    let textures = match base.textures.len() {
        0 => String::new(),
        t => format!(" and {t} texture{}", if t == 1 { "" } else { "s" }),
    };
    outln!(
        "base mesh   {} and {}{textures} (frame 0, vertex 3i+j = corner j of fragment i)",
        base.obj.display(),
        base.mtl.display()
    );
    outln!(
        "size        {:.1} MiB of cache ({bytes} bytes)",
        bytes as f64 / (1u64 << 20) as f64
    );
    outln!("engine      {}", engine.name());
    outln!("wall time   {:.2} s", start.elapsed().as_secs_f64());
}
