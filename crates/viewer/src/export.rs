//! PNG export of the whole animation on a background thread, through the frame loop
//! of `exploder render` (`exploder_render::frame_loop`): the same file names
//! (`frame_00000.png`, …), atomic writes and overwrite rule. The export runs its own
//! copy of the simulation (CPU engine, from time 0) and its own offscreen renderer on
//! the window's device (or a new one when there is none). The UI polls
//! [`ExportJob::progress`] and stays responsive; [`ExportJob::cancel`] stops after
//! the current frame. SIGINT or SIGTERM during an export stops it the same way and then
//! ends the viewer with exit code 130 or 143 (see [`Signals`]); more than
//! [`DEFAULT_MAX_FRAMES`] frames are refused before it starts.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::thread::JoinHandle;

use exploder_engine::Engine;
use exploder_gpu::{BackendChoice, GpuContext};
use exploder_render::frame_loop::{
    DEFAULT_MAX_FRAMES, Existing, FrameJob, FrameLoopError, FrameProgress, Interrupt,
    check_frame_count, render_frames,
};
use exploder_render::{MotionBlur, View};
use exploder_sim::{Scene, Simulation};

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

/// How far an export is.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Progress {
    /// Frames written.
    pub done: u64,
    /// Frames to write.
    pub total: u64,
    /// The thread has stopped (done, failed or cancelled).
    pub finished: bool,
    /// Stopped by [`ExportJob::cancel`].
    pub cancelled: bool,
    /// Why it failed.
    pub error: Option<String>,
    /// It was refused before rendering because frames exist in the folder.
    pub refused: bool,
    /// The folder written to.
    pub dir: PathBuf,
}

/// Everything an export needs, owned by its thread.
#[derive(Debug)]
pub struct ExportSpec {
    /// Output folder (created if missing).
    pub dir: PathBuf,
    /// Image size in pixels.
    pub size: [u32; 2],
    /// Frames to write (frame 0 is time 0, frame `k` at `k / fps`).
    pub frames: u64,
    /// The scene as edited: frame rate, steps, bomb colours.
    pub scene: Scene,
    /// The simulation at time 0.
    pub start: Simulation,
    /// Camera, style and bounds.
    pub view: View,
    /// The window's device, or `None` to open one.
    pub device: Option<Arc<GpuContext>>,
    /// Replace frames that exist (otherwise the export is refused before it renders).
    pub overwrite: bool,
}

/// A running (or finished) export.
#[derive(Debug)]
pub struct ExportJob {
    progress: Arc<Mutex<Progress>>,
    cancel: Arc<AtomicBool>,
    handle: Option<JoinHandle<()>>,
}

impl ExportJob {
    /// Starts the export thread; `repaint` is asked to repaint after each frame.
    pub fn start(spec: ExportSpec, repaint: Option<egui::Context>) -> ExportJob {
        let progress = Arc::new(Mutex::new(Progress {
            total: spec.frames,
            dir: spec.dir.clone(),
            ..Progress::default()
        }));
        let cancel = Arc::new(AtomicBool::new(false));
        let (p, c) = (progress.clone(), cancel.clone());
        let signals = Signals::get();
        let spawned = std::thread::Builder::new()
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
            });
        let handle = match spawned {
            Ok(h) => Some(h),
            Err(e) => {
                if let Ok(mut g) = progress.lock() {
                    g.finished = true;
                    g.error = Some(format!("could not start the export thread: {e}"));
                }
                None
            }
        };
        ExportJob {
            progress,
            cancel,
            handle,
        }
    }

    /// A copy of the progress.
    pub fn progress(&self) -> Progress {
        self.progress
            .lock()
            .map(|g| g.clone())
            .unwrap_or_else(|_| Progress {
                finished: true,
                error: Some("the export thread panicked".into()),
                ..Progress::default()
            })
    }

    /// Asks the thread to stop after the frame it is on.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// Waits for the thread to end and returns the final progress.
    pub fn wait(mut self) -> Progress {
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
        self.progress()
    }
}

impl Drop for ExportJob {
    fn drop(&mut self) {
        self.cancel();
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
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

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;
    use exploder_sim::Fragments;
    use glam::Vec3;

    #[test]
    fn more_than_the_frame_cap_is_refused_before_anything_starts() {
        let dir = std::env::temp_dir().join(format!("exploder-export-cap-{}", std::process::id()));
        let scene = Scene::from_toml_str(
            "[mesh]\npath = \"m.obj\"\n[simulation]\nfps = 50\nduration = 2000\n",
            std::path::Path::new("cap.toml"),
        )
        .unwrap();
        assert_eq!(scene.frame_count(), 100_001);
        let tris = [[Vec3::ZERO, Vec3::X, Vec3::Y]];
        let spec = ExportSpec {
            dir: dir.clone(),
            size: [32, 24],
            frames: scene.frame_count(),
            view: View::for_scene(&scene, (Vec3::ZERO, Vec3::ONE), 1.0),
            start: Simulation::new(Fragments::from_triangles(&tris), vec![], None, 0.01),
            scene,
            // No device: the refusal comes before one would be opened.
            device: None,
            overwrite: false,
        };
        let progress = ExportJob::start(spec, None).wait();
        assert_eq!(
            progress.error.as_deref(),
            Some(
                "100001 frames requested, more than the limit of 100000: shorten the scene, \
                 or render it with `exploder render --max-frames 100001`"
            )
        );
        assert!(progress.finished && !progress.refused && progress.done == 0);
        assert!(!dir.exists(), "nothing was created");
    }
}
