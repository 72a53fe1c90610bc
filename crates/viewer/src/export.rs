//! PNG export of the whole animation on a background thread, through the frame loop
//! of `exploder render` (`exploder_render::frame_loop`): the same file names
//! (`frame_00000.png`, …), atomic writes and overwrite rule. The export runs its own
//! copy of the simulation (CPU engine, from time 0) and its own offscreen renderer on
//! the window's device (or a new one when there is none). The UI polls
//! [`ExportJob::progress`] and stays responsive; [`ExportJob::cancel`] stops after
//! the current frame.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use exploder_engine::Engine;
use exploder_gpu::{BackendChoice, GpuContext};
use exploder_render::View;
use exploder_render::frame_loop::{FrameJob, FrameLoopError, FrameProgress, render_frames};
use exploder_sim::{Scene, Simulation};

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
        let spawned = std::thread::Builder::new()
            .name("exploder-export".into())
            .spawn(move || {
                let result = export(spec, &p, &c, repaint.as_ref());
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
        self.cancel.load(Ordering::Relaxed)
    }
}

fn export(
    spec: ExportSpec,
    progress: &Mutex<Progress>,
    cancel: &AtomicBool,
    repaint: Option<&egui::Context>,
) -> Result<(), String> {
    let ctx = match spec.device {
        Some(ctx) => ctx,
        None => Arc::new(GpuContext::new(BackendChoice::Auto).map_err(|e| e.to_string())?),
    };
    let job = FrameJob {
        dir: spec.dir,
        frames: spec.frames,
        fps: spec.scene.simulation.fps,
        scene: spec.scene,
        size: (spec.size[0], spec.size[1]),
        samples: 4,
        view: spec.view,
        gif: None,
        overwrite: spec.overwrite,
        profile: false,
    };
    let mut engine = Engine::cpu_engine(spec.start);
    let mut report = Report {
        progress,
        cancel,
        repaint,
    };
    match render_frames(&ctx, &mut engine, &job, &mut report) {
        Ok(_) => Ok(()),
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
