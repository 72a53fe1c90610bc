//! The desktop's side of [`crate::platform`]: the export thread with its signal handling,
//! files written atomically, wgpu error scopes waited for.

use std::future::Future;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::thread::JoinHandle;

use exploder_engine::Engine;
use exploder_gpu::{BackendChoice, GpuContext};
use exploder_render::MotionBlur;
use exploder_render::frame_loop::{
    DEFAULT_MAX_FRAMES, Existing, FrameJob, FrameLoopError, FrameProgress, Interrupt,
    check_frame_count, render_frames,
};
use exploder_sim::LoadedScene;

use crate::export::{ExportSpec, Progress};

/// Whether the GPU engine may run (`auto` and `gpu` in the Simulation section).
pub const GPU_ENGINE: bool = true;

/// Whether the view's display copy goes through a buffer on wgpu's GL backend: desktop
/// GL copies between the sRGB and plain formats directly.
pub const GL_COPY_VIA_BUFFER: bool = false;

/// Dropped files are opened by their paths here.
pub(crate) fn read_dropped(
    _dropped: &[egui::DroppedFileHandle],
) -> Option<crate::app::DroppedBytes> {
    None
}

/// The viewer's SIGINT and SIGTERM handling, installed with the first export: while an
/// export runs, a signal stops it cleanly (finished frames whole, no temporary file)
/// and the export thread then ends the process; while none runs, a signal ends the
/// viewer at once with the same exit code, as before any export.
#[derive(Debug)]
struct Signals {
    interrupt: Interrupt,
    /// True while no export runs: a signal then ends the process directly.
    idle: Arc<AtomicBool>,
}

impl Signals {
    /// The process's handlers, installed on first use; `None` if that failed (exports
    /// then run without them, and a signal kills the viewer as it always did).
    fn get() -> Option<&'static Signals> {
        static SIGNALS: OnceLock<Option<Signals>> = OnceLock::new();
        SIGNALS
            .get_or_init(|| {
                let idle = Arc::new(AtomicBool::new(true));
                // First, so that a signal still ends an idle viewer if what follows fails.
                for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
                    let code = i32::from(Interrupt::exit_code(sig));
                    signal_hook::flag::register_conditional_shutdown(sig, code, idle.clone())
                        .ok()?;
                }
                let interrupt = Interrupt::install().ok()?;
                Some(Signals { interrupt, idle })
            })
            .as_ref()
    }
}

/// Starts the export thread for `spec`, reporting into `progress`; `cancel` stops it
/// after the current frame and `repaint` is asked to repaint after each frame.
pub(crate) fn spawn_export(
    spec: ExportSpec,
    p: Arc<Mutex<Progress>>,
    c: Arc<AtomicBool>,
    repaint: Option<egui::Context>,
) -> Result<JoinHandle<()>, String> {
    let signals = Signals::get();
    std::thread::Builder::new()
        .name("exploder-export".into())
        .spawn(move || {
            if let Some(s) = signals {
                s.idle.store(false, Ordering::SeqCst);
            }
            let interrupt = signals.map(|s| &s.interrupt);
            let result = export(spec, &p, &c, interrupt, repaint.as_ref());
            if let Some(sig) = interrupt.and_then(Interrupt::signal) {
                // Stopped by a signal: the files are in order, the viewer ends as
                // the signal asked, without running other threads' exit handlers.
                signal_hook::low_level::exit(i32::from(Interrupt::exit_code(sig)));
            }
            if let Some(s) = signals {
                s.idle.store(true, Ordering::SeqCst);
            }
            if let Ok(mut g) = p.lock() {
                g.finished = true;
                g.cancelled = c.load(Ordering::Relaxed);
                if let Err(e) = result {
                    g.error = Some(e);
                }
            }
            if let Some(ctx) = repaint {
                ctx.request_repaint();
            }
        })
        .map_err(|e| format!("could not start the export thread: {e}"))
}

/// The export thread's progress reports and cancel flag.
struct Report<'a> {
    progress: &'a Mutex<Progress>,
    cancel: &'a AtomicBool,
    interrupt: Option<&'a Interrupt>,
    repaint: Option<&'a egui::Context>,
}

impl FrameProgress for Report<'_> {
    fn frame_done(&mut self, done: u64, _total: u64) {
        if let Ok(mut g) = self.progress.lock() {
            g.done = done;
        }
        if let Some(ctx) = self.repaint {
            ctx.request_repaint();
        }
    }

    fn cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed) || self.interrupt.is_some_and(Interrupt::stopped)
    }
}

fn export(
    spec: ExportSpec,
    progress: &Mutex<Progress>,
    cancel: &AtomicBool,
    interrupt: Option<&Interrupt>,
    repaint: Option<&egui::Context>,
) -> Result<(), String> {
    // Before a device is opened (the frame loop checks again).
    check_frame_count(spec.frames, DEFAULT_MAX_FRAMES).map_err(|e| too_many(&e, spec.frames))?;
    let ctx = match spec.device {
        Some(ctx) => ctx,
        None => Arc::new(GpuContext::new(BackendChoice::Auto).map_err(|e| e.to_string())?),
    };
    let job = FrameJob {
        dir: spec.dir,
        frames: spec.frames,
        first: 0,
        fps: spec.scene.simulation.fps,
        size: (spec.size[0], spec.size[1]),
        samples: 4,
        view: spec.view,
        gif: None,
        existing: if spec.overwrite {
            Existing::Replace
        } else {
            Existing::Refuse
        },
        max_frames: DEFAULT_MAX_FRAMES,
        profile: false,
        // The scene's settings (the document's, edited live in the viewer).
        motion_blur: MotionBlur::of_scene(&spec.scene),
        scene: spec.scene,
    };
    let mut engine = Engine::cpu_engine(spec.start);
    let mut report = Report {
        progress,
        cancel,
        interrupt,
        repaint,
    };
    match render_frames(&ctx, &mut engine, &job, &mut report) {
        Ok(_) => Ok(()),
        Err(e @ FrameLoopError::TooManyFrames { frames, .. }) => Err(too_many(&e, frames)),
        Err(e) => {
            if matches!(e, FrameLoopError::Exists { .. })
                && let Ok(mut g) = progress.lock()
            {
                g.refused = true;
            }
            Err(e.to_string())
        }
    }
}

/// The frame cap's refusal, with the way round it.
fn too_many(e: &FrameLoopError, frames: u64) -> String {
    format!("{e}: shorten the scene, or render it with `exploder render --max-frames {frames}`")
}

/// Writes `loaded` (already [`crate::document::moved_to`] its file) as TOML: first to a
/// temporary file beside it, then renamed, so a failed write never leaves half a scene.
pub(crate) fn write_scene(loaded: &LoadedScene) -> Result<(), String> {
    let path = &loaded.path;
    let text = loaded.scene.to_toml_string();
    let dir = crate::document::scene_dir(path);
    if !dir.is_dir() {
        return Err(format!(
            "{}: folder {} does not exist",
            path.display(),
            dir.display()
        ));
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "scene.toml".into());
    let tmp = dir.join(format!(".{name}.tmp"));
    std::fs::write(&tmp, text).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("{}: {e}", path.display())
    })
}

/// The error of a popped wgpu error scope, waited for.
pub(crate) fn scope_error<F>(popped: F) -> Option<wgpu::Error>
where
    F: Future<Output = Option<wgpu::Error>>,
{
    pollster::block_on(popped)
}
