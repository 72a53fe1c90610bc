//! `exploder export SCENE -o FILE.glb`: the animation as glTF 2.0, one node per fragment
//! with its triangle in its rest frame and LINEAR translation (and, with docs/model.md
//! §5.3 rotation, rotation) keys at every frame, times in seconds; or, with `--format
//! pc2|mdd` or such an extension, a point cache plus its base mesh ([`point_cache`]);
//! with `--format usda` or `.usda`, a text USD layer ([`usda`]); with `--format usd`,
//! `.usd` or `.usdc`, the same stage as a binary crate file ([`usdc`]).
//! Frame `k` is the state `render` draws as `frame_k.png` (step `steps_until(k / fps)`).
//! Each collider is a mesh node of its own with translation keys ([`colliders`]).
//!
//! The document is built and its size checked against `--max-size` before anything
//! is simulated; the outputs are opened under temporary names first (an unwritable
//! path fails at once) and renamed into place when complete.

pub mod base_mesh;
pub mod cache_layout;
pub mod files;
pub mod format;
pub mod point_cache;
pub mod usda;
pub mod usda_look;
pub mod usdc;
pub mod usdc_crate;
pub mod usdc_look;
pub mod usdc_prim;
pub mod usdc_sections;

// The glTF document and buffer are built in `exploder-export` (shared with the web build).
pub use exploder_export::{bin, colliders, document, layout, look, prism};

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;
use exploder_engine::Engine;
use exploder_gpu::GpuError;
use exploder_render::frame_loop::{DEFAULT_MAX_FRAMES, Existing, Interrupt};
use exploder_sim::{Fragments, LoadedScene};

use crate::engine_args::{BackendArgs, EngineArgs};
use crate::frames::{FrameRangeArgs, TimingArgs, progress_bar};
use bin::Bin;
use exploder_export::{GltfError, GltfOptions, GltfPlan};
use files::{Outputs, Pending};

pub use exploder_export::DEFAULT_MAX_SIZE_MIB;

/// The largest point cache written unless `--max-size` allows more, in MiB: caches are
/// streamed, so this only guards the disk against a mistyped frame count.
pub const DEFAULT_CACHE_MAX_SIZE_MIB: u64 = 32768;

/// Arguments of `exploder export`.
#[derive(clap::Args, Debug)]
#[command(
    // An export's frames are keys of one file, not images.
    mut_arg("frames", |a| a.help("Number of frames in the run (frame k at time k / fps)")),
    mut_arg("duration", |a| a.help(
        "Seconds of the run: frames 0 ..= duration · fps (default: the scene's duration)"
    )),
    mut_arg("fps", |a| a.help(
        "Keys per second (default: the scene's fps; the simulation keeps its step)"
    )),
    mut_arg("engine", |a| a.help("Which engine runs the simulation")),
)]
pub struct ExportArgs {
    /// Scene file (.toml).
    pub scene: PathBuf,
    /// Output file: .glb (default out/<scene file stem>.glb), .gltf with --gltf, or a
    /// point cache .pc2 / .mdd (its base mesh FILE.obj + FILE.mtl beside it), or a
    /// binary USD layer .usd / .usdc or a text one .usda.
    #[arg(short = 'o', long = "out", value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// The format (default: from -o's extension, else gltf): gltf, pc2, mdd, usd
    /// (binary) or usda (text).
    #[arg(long, value_enum, value_name = "FORMAT")]
    pub format: Option<format::FormatArg>,
    /// Write JSON (FILE.gltf) plus its buffer (FILE.bin) instead of one .glb.
    #[arg(long)]
    pub gltf: bool,
    /// `--frames`, `--duration`, `--fps`.
    #[command(flatten)]
    pub timing: TimingArgs,
    /// Which frames of the run to export (their times stay k / fps).
    #[command(flatten)]
    pub range: FrameRangeArgs,
    /// `--engine`.
    #[command(flatten)]
    pub engine: EngineArgs,
    /// Replace the output files if they exist.
    #[arg(long)]
    pub overwrite: bool,
    /// Write each fragment as a prism this thick (scene units; 0: flat triangles), as
    /// the renderer draws it (default: the scene's `[render] thickness`); glTF only,
    /// point caches and USD are flat.
    #[arg(long, value_name = "T", value_parser = parse_thickness, allow_negative_numbers = true)]
    pub thickness: Option<f32>,
    /// Refuse an export larger than this many MiB (default: 2048 for glTF, 32768 for
    /// point caches and USD).
    #[arg(long, value_name = "MIB")]
    pub max_size: Option<u64>,
    /// Refuse to start a run of more frames than this.
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MAX_FRAMES)]
    pub max_frames: u64,
    /// `--backend`.
    #[command(flatten)]
    pub backend: BackendArgs,
    /// How meshes are read (`--allow-outside-paths`).
    #[command(flatten)]
    pub load: crate::load_args::LoadArgs,
}

/// Why an export failed (besides bad input, which is a [`crate::usage::UsageError`] or the
/// scene's `SimError`).
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The export would be larger than the limit.
    #[error("{}", exploder_export::TooLarge {
        bytes: *bytes, limit_mib: *limit_mib, fragments: *fragments, frames: *frames
    })]
    TooLarge {
        /// Bytes the export would have.
        bytes: u64,
        /// The limit in MiB.
        limit_mib: u64,
        /// Fragments.
        fragments: u64,
        /// Frames.
        frames: u64,
    },
    /// An output cannot be written.
    #[error("{}: cannot write: {reason}", path.display())]
    Write {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
    /// The glTF JSON could not be serialised.
    #[error("cannot serialise the glTF document: {0}")]
    Json(String),
    /// The simulation failed.
    #[error(transparent)]
    Engine(#[from] GpuError),
    /// Stopped by SIGINT or SIGTERM before anything was written.
    #[error("stopped by {}: nothing written", Interrupt::name(*.0))]
    Stopped(i32),
}

impl From<GltfError> for ExportError {
    fn from(e: GltfError) -> Self {
        match e {
            GltfError::TooLarge(t) => ExportError::TooLarge {
                bytes: t.bytes,
                limit_mib: t.limit_mib,
                fragments: t.fragments,
                frames: t.frames,
            },
            GltfError::Json(e) => ExportError::Json(e),
        }
    }
}

impl ExportError {
    /// The exit code of a stopped export (130, 143), else `None`.
    pub fn signal_exit_code(&self) -> Option<u8> {
        match self {
            ExportError::Stopped(s) => Some(Interrupt::exit_code(*s)),
            _ => None,
        }
    }
}

impl ExportArgs {
    /// `--max-size` in MiB, or the default for glTF or (`cache`) point caches.
    pub fn max_size_mib(&self, cache: bool) -> u64 {
        let default = match cache {
            true => DEFAULT_CACHE_MAX_SIZE_MIB,
            false => DEFAULT_MAX_SIZE_MIB,
        };
        self.max_size.unwrap_or(default)
    }

    /// The overwrite rule of `--overwrite`.
    pub fn existing(&self) -> Existing {
        match self.overwrite {
            true => Existing::Replace,
            false => Existing::Refuse,
        }
    }
}

/// Runs the command: glTF, or a point cache ([`point_cache::run`]).
pub fn run(args: &ExportArgs) -> anyhow::Result<()> {
    let target = format::target(args.format, args.gltf, args.out.as_deref(), &args.scene)?;
    match target {
        format::Target::Gltf(outputs) => run_gltf(args, outputs),
        format::Target::Cache(kind, path) => point_cache::run(args, kind, &path),
        format::Target::Usda(path) => usda::run(args, &path, false),
        format::Target::Usdc(path) => usda::run(args, &path, true),
    }
}

/// Writes the glTF export to `outputs`.
fn run_gltf(args: &ExportArgs, outputs: Outputs) -> anyhow::Result<()> {
    let start = Instant::now();
    let interrupt = Interrupt::install().context("cannot install the signal handlers")?;
    let loaded = LoadedScene::load(&args.scene)?;
    let (fps, range) = frames_and_outputs(args, &loaded, &outputs)?;
    let built = loaded.build_with(&args.load.options())?;
    let options = GltfOptions {
        fps,
        range: range.clone(),
        thickness: args.thickness,
        bin_uri: outputs.bin_uri(),
        max_size_mib: args.max_size_mib(false),
    };
    let plan = GltfPlan::new(&loaded.scene, &built, &options).map_err(ExportError::from)?;
    let (shape, times, bytes, thickness) = (plan.shape, &plan.times, plan.bytes, plan.thickness);
    let pending: Vec<Pending> = outputs
        .all()
        .map(Pending::create)
        .collect::<Result<_, _>>()?;
    let mut engine = args.engine.open(&args.backend, &built.simulation)?;
    let mut bin = plan.bin();
    let steps = |k: u64| loaded.scene.steps_until(k as f32 / fps);
    simulate(&mut engine, &mut bin, range.clone(), steps, &interrupt)?;
    write(pending, &plan.json, &bin.bytes)?;
    let extra = outputs
        .bin
        .as_ref()
        .map_or(String::new(), |b| format!(" and {}", b.display()));
    outln!(
        "exported    {} fragments × {} frames (frames {}..={}, t = {} … {} s) to {}{extra}",
        shape.fragments,
        shape.frames,
        range.start,
        range.end - 1,
        times[0],
        times[times.len() - 1],
        outputs.main.display(),
    );
    let keys = match shape.rotation {
        true => "translation and rotation keys",
        false => "translation keys",
    };
    outln!(
        "size        {:.1} MiB ({keys})",
        bytes as f64 / (1u64 << 20) as f64
    );
    if thickness > 0.0 {
        outln!("thickness   {thickness} (each fragment a prism of 8 triangles)");
    }
    if !plan.tracks.is_empty() {
        outln!("colliders   {} (a node each)", plan.tracks.len());
    }
    outln!("engine      {}", engine.name());
    outln!("wall time   {:.2} s", start.elapsed().as_secs_f64());
    Ok(())
}

/// The frame rate and the frames to export, with the output files (which must not
/// exist unless `--overwrite`) checked before anything is built.
fn frames_and_outputs(
    args: &ExportArgs,
    loaded: &LoadedScene,
    outputs: &Outputs,
) -> anyhow::Result<(f32, std::ops::Range<u64>)> {
    let (fps, range) =
        args.timing
            .resolve(&loaded.scene, &args.range, args.max_frames, "export")?;
    outputs
        .check(args.existing())
        .map_err(crate::render_cmd::loop_error)?;
    Ok((fps, range))
}

/// Advances `engine` frame by frame (frame `k` at step `steps(k)`, as `render` does)
/// up to the end of `range`, recording the frames in `range` into `bin`.
fn simulate(
    engine: &mut Engine,
    bin: &mut Bin,
    range: std::ops::Range<u64>,
    steps: impl Fn(u64) -> u64,
    interrupt: &Interrupt,
) -> Result<(), ExportError> {
    let first = range.start;
    let wanted = |k: u64| range.contains(&k);
    each_frame(engine, range.end, steps, interrupt, wanted, |k, f| {
        bin.record(k - first, f);
        Ok(())
    })
}

/// Steps `engine` through frames `0..frames` (frame `k` at step `steps(k)`) under a
/// progress bar, and calls `visit` with the fragments at each frame `wanted` names: the
/// one frame loop of every exporter. A signal stops it with [`ExportError::Stopped`].
pub(crate) fn each_frame(
    engine: &mut Engine,
    frames: u64,
    steps: impl Fn(u64) -> u64,
    interrupt: &Interrupt,
    wanted: impl Fn(u64) -> bool,
    mut visit: impl FnMut(u64, &Fragments) -> Result<(), ExportError>,
) -> Result<(), ExportError> {
    let bar = progress_bar(frames, "frames simulated");
    for k in 0..frames {
        if let Some(s) = interrupt.signal() {
            bar.finish_and_clear();
            return Err(ExportError::Stopped(s));
        }
        engine.advance_to_step(steps(k))?;
        if wanted(k) {
            visit(k, &engine.download()?.fragments)?;
        }
        bar.set_position(k + 1);
    }
    bar.finish_and_clear();
    Ok(())
}

/// `--thickness`: a finite number ≥ 0 (clap names the option and exits 2).
fn parse_thickness(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(t) if t.is_finite() && t >= 0.0 => Ok(t),
        Ok(t) => Err(format!("must be a finite number ≥ 0, got {t}")),
        Err(e) => Err(e.to_string()),
    }
}

/// Writes the files: a GLB (`pending` is one file), or the `.gltf` and its `.bin`.
fn write(pending: Vec<Pending>, json: &[u8], bin: &[u8]) -> Result<(), ExportError> {
    let mut files = pending.into_iter();
    let (Some(main), bin_file) = (files.next(), files.next()) else {
        return Ok(());
    };
    match bin_file {
        Some(b) => {
            b.commit(|w| std::io::Write::write_all(w, bin).map_err(|e| e.to_string()))?;
            main.commit(|w| std::io::Write::write_all(w, json).map_err(|e| e.to_string()))
        }
        None => main.commit(|w| {
            exploder_export::glb(json, bin)
                .to_writer(w)
                .map_err(|e| e.to_string())
        }),
    }
}
