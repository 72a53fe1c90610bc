//! PNG export of the whole animation on a background thread: its own copy of the
//! simulation (CPU reference, from time 0), its own offscreen renderer on the same
//! wgpu device as the window (or a new one when there is none), frames written as
//! `frame_0000.png`, `frame_0001.png`, … The UI polls [`ExportJob::progress`] and
//! stays responsive; [`ExportJob::cancel`] stops after the current frame.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use exploder_render::output::write_png;
use exploder_render::{CpuFragments, Offscreen, View, frame_spheres};
use exploder_sim::Simulation;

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
    /// The folder written to.
    pub dir: PathBuf,
}

/// The wgpu objects to render with.
#[derive(Clone, Debug)]
pub struct Device {
    /// Adapter (for the sample count).
    pub adapter: wgpu::Adapter,
    /// Device.
    pub device: wgpu::Device,
    /// Queue.
    pub queue: wgpu::Queue,
}

/// Everything an export needs, owned by its thread.
#[derive(Debug)]
pub struct ExportSpec {
    /// Output folder (created if missing).
    pub dir: PathBuf,
    /// Image size in pixels.
    pub size: [u32; 2],
    /// Frames to write (frame 0 is time 0).
    pub frames: u64,
    /// RK4 steps per frame.
    pub substeps: u32,
    /// The simulation at time 0.
    pub start: Simulation,
    /// Camera, style and bounds.
    pub view: View,
    /// Marker colour of each given bomb.
    pub colors: Vec<[f32; 3]>,
    /// The window's device, or `None` to open one.
    pub device: Option<Device>,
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

fn export(
    spec: ExportSpec,
    progress: &Mutex<Progress>,
    cancel: &AtomicBool,
    repaint: Option<&egui::Context>,
) -> Result<(), String> {
    let ExportSpec {
        dir,
        size: [w, h],
        frames,
        substeps,
        start: mut sim,
        view,
        colors,
        device,
    } = spec;
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let own;
    let dev = match device {
        Some(d) => d,
        None => {
            own = exploder_gpu::GpuContext::new(exploder_gpu::BackendChoice::Auto)
                .map_err(|e| e.to_string())?;
            Device {
                adapter: own.adapter.clone(),
                device: own.device.clone(),
                queue: own.queue.clone(),
            }
        }
    };
    let mut off =
        Offscreen::new(&dev.adapter, &dev.device, w, h, view, 2).map_err(|e| e.to_string())?;
    let fragments = CpuFragments::new(&dev.device, &off.renderer, &sim.fragments);
    let color = |i: usize| {
        colors
            .get(i)
            .copied()
            .unwrap_or_else(|| exploder_sim::scene::default_bomb_color(i))
    };
    for f in 0..frames {
        if cancel.load(Ordering::Relaxed) {
            return Ok(());
        }
        if f > 0 {
            sim.run_steps(u64::from(substeps));
        }
        fragments.upload_state(&dev.queue, &sim.fragments);
        let spheres = frame_spheres(
            &off.view.style,
            off.view.scale(),
            sim.time(),
            sim.given_bombs(),
            color,
            sim.spawned_bombs(),
            sim.ball(),
        );
        let image = off
            .render(&dev.device, &dev.queue, fragments.bindings(), &spheres)
            .map_err(|e| e.to_string())?;
        write_png(&image, &dir.join(format!("frame_{f:04}.png"))).map_err(|e| e.to_string())?;
        if let Ok(mut g) = progress.lock() {
            g.done = f + 1;
        }
        if let Some(ctx) = repaint {
            ctx.request_repaint();
        }
    }
    Ok(())
}
