//! The browser's side of [`crate::platform`]: no threads, no files, no blocking.

use std::future::Future;
use std::pin::pin;
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};
use std::task::{Context, Poll, Waker};
use std::thread::JoinHandle;

use exploder_sim::LoadedScene;

use crate::export::{ExportSpec, Progress};

/// Whether the GPU engine may run (`auto` and `gpu` in the Simulation section): on
/// WebGPU, where its keyframes stay on the device and readbacks arrive over frames.
pub const GPU_ENGINE: bool = true;

/// Whether the view's display copy goes through a buffer on wgpu's GL backend: WebGL2
/// (GLES 3.0) refuses to copy an sRGB texture into a plain one directly.
pub const GL_COPY_VIA_BUFFER: bool = true;

/// The names and bytes of files dropped on the canvas (the browser gives no paths),
/// read over the next frames.
pub(crate) fn read_dropped(
    dropped: &[egui::DroppedFileHandle],
) -> Option<crate::app::DroppedBytes> {
    let files = dropped.to_vec();
    Some(crate::pending::Pending::new(async move {
        let mut out = Vec::new();
        for f in &files {
            let name = f.path().display().to_string();
            let bytes = f.bytes_async().await.map_err(|e| format!("{name}: {e}"))?;
            out.push((name, bytes));
        }
        Ok(out)
    }))
}

/// Frame export needs threads and a folder to write to.
pub(crate) fn spawn_export(
    _spec: ExportSpec,
    _progress: Arc<Mutex<Progress>>,
    _cancel: Arc<AtomicBool>,
    _repaint: Option<egui::Context>,
) -> Result<JoinHandle<()>, String> {
    Err("exporting frames needs the desktop viewer (`exploder view`) or `exploder render`".into())
}

/// A page cannot write files: it downloads the scene's TOML instead.
pub(crate) fn write_scene(loaded: &LoadedScene) -> Result<(), String> {
    Err(format!(
        "{}: the browser cannot write files; download the scene instead",
        loaded.path.display()
    ))
}

/// The error of a popped wgpu error scope when it is known at once (WebGL 2 reports
/// synchronously); WebGPU's arrives later, and the browser's console shows it.
pub(crate) fn scope_error<F>(popped: F) -> Option<wgpu::Error>
where
    F: Future<Output = Option<wgpu::Error>>,
{
    match pin!(popped).poll(&mut Context::from_waker(Waker::noop())) {
        Poll::Ready(e) => e,
        Poll::Pending => None,
    }
}
