//! PNG export of the whole animation on a background thread, through the frame loop
//! of `exploder render` (`exploder_render::frame_loop`): the same file names
//! (`frame_00000.png`, …), atomic writes and overwrite rule. The export runs its own
//! copy of the simulation (CPU engine, from time 0) and its own offscreen renderer on
//! the window's device (or a new one when there is none). The UI polls
//! [`ExportJob::progress`] and stays responsive; [`ExportJob::cancel`] stops after
//! the current frame. SIGINT or SIGTERM during an export stops it the same way and then
//! ends the viewer with exit code 130 or 143; more than
//! `exploder_render::frame_loop::DEFAULT_MAX_FRAMES` frames are refused before it starts.
//! The thread itself is the desktop's (`platform`): a browser build refuses to export.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use exploder_gpu::GpuContext;
use exploder_render::View;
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
        let spawned =
            crate::platform::spawn_export(spec, progress.clone(), cancel.clone(), repaint);
        let handle = match spawned {
            Ok(h) => Some(h),
            Err(e) => {
                if let Ok(mut g) = progress.lock() {
                    g.finished = true;
                    g.error = Some(e);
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
