//! Where headless frames go: PNG files encoded on a pool of threads (a bounded queue,
//! so rendering runs ahead by a few frames at most) and, optionally, a GIF assembled
//! on its own thread. Every file is written atomically (see [`crate::output`]).

use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver, Sender, SyncSender};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::error::RenderError;
use crate::output::{GifWriter, write_png};
use crate::readback::Image;

/// The file name of frame `k`: `frame_00000.png`, …
pub fn frame_file_name(k: u64) -> String {
    format!("frame_{k:05}.png")
}

/// The frames (and GIF) of a run that already exist: what `--overwrite` would replace.
pub fn existing_outputs(dir: &Path, frames: Range<u64>, gif: Option<&Path>) -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = frames
        .map(|k| dir.join(frame_file_name(k)))
        .filter(|p| p.symlink_metadata().is_ok())
        .collect();
    if let Some(g) = gif
        && g.symlink_metadata().is_ok()
    {
        out.push(g.to_owned());
    }
    out
}

/// How a GIF of the run is made.
#[derive(Clone, Debug, PartialEq)]
pub struct GifOptions {
    /// The file.
    pub path: PathBuf,
    /// Use every `every`-th frame (GIF delays are in hundredths of a second, and
    /// viewers slow down delays under 2).
    pub every: u64,
    /// Delay of each GIF frame in hundredths of a second.
    pub delay_cs: u16,
    /// Largest GIF width; frames are shrunk by an integer factor to fit.
    pub max_width: u32,
}

impl GifOptions {
    /// A GIF at `path` of an animation at `fps`, at most 25 frames per second and
    /// `max_width` pixels wide.
    pub fn for_fps(path: PathBuf, fps: f32, max_width: u32) -> GifOptions {
        let every = (fps / 25.0).ceil().max(1.0) as u64;
        let delay_cs = (100.0 * every as f32 / fps).round().clamp(2.0, 65535.0) as u16;
        GifOptions {
            path,
            every,
            delay_cs,
            max_width,
        }
    }
}

/// Time spent by the sink's threads.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SinkStats {
    /// Frames written.
    pub written: u64,
    /// PNG encoding and writing, summed over the encoder threads.
    pub encode: Duration,
    /// GIF quantisation and writing.
    pub gif: Duration,
    /// Time [`FrameSink::push`] waited for a free place in the queue.
    pub blocked: Duration,
    /// Encoder threads.
    pub threads: usize,
}

struct Job {
    path: PathBuf,
    image: Arc<Image>,
}

/// The GIF thread: every how many frames it takes one, where to send them, its handle
/// (which returns the time it was busy).
type GifThread = (
    u64,
    SyncSender<Arc<Image>>,
    JoinHandle<Result<Duration, RenderError>>,
);

/// A pool of PNG encoder threads (and a GIF thread) fed through a bounded queue.
pub struct FrameSink {
    jobs: Option<SyncSender<Job>>,
    workers: Vec<JoinHandle<()>>,
    errors: Receiver<RenderError>,
    encode_nanos: Arc<AtomicU64>,
    /// Frames written completely.
    written: Arc<AtomicU64>,
    gif: Option<GifThread>,
    /// Set when the sink is dropped without [`FrameSink::finish`]: the GIF is abandoned.
    abandoned: Arc<AtomicBool>,
    blocked: Duration,
    threads: usize,
}

/// PNG encoder thread `i`: takes jobs from `rx` until it closes, adds its busy time
/// and each frame written to `counters`, sends errors to `errors`.
fn spawn_encoder(
    i: usize,
    rx: Arc<Mutex<Receiver<Job>>>,
    errors: Sender<RenderError>,
    counters: (Arc<AtomicU64>, Arc<AtomicU64>),
) -> Result<JoinHandle<()>, RenderError> {
    let (nanos, written) = counters;
    std::thread::Builder::new()
        .name(format!("png-encoder-{i}"))
        .spawn(move || {
            loop {
                // The lock is held only while taking the next job.
                let job = match rx.lock() {
                    Ok(r) => r.recv(),
                    Err(_) => return,
                };
                let Ok(job) = job else { return };
                let start = Instant::now();
                let result = write_png(&job.image, &job.path);
                nanos.fetch_add(start.elapsed().as_nanos() as u64, Ordering::Relaxed);
                match result {
                    Ok(()) => {
                        written.fetch_add(1, Ordering::SeqCst);
                    }
                    Err(e) => {
                        let _ = errors.send(e);
                    }
                }
            }
        })
        .map_err(|e| RenderError::Thread(format!("cannot start an encoder thread: {e}")))
}

/// The GIF thread of `opts`; it stops early, removing its temporary file, once
/// `abandoned` is set.
fn spawn_gif(opts: GifOptions, abandoned: Arc<AtomicBool>) -> Result<GifThread, RenderError> {
    let (tx, rx) = mpsc::sync_channel::<Arc<Image>>(2);
    let every = opts.every.max(1);
    let handle = std::thread::Builder::new()
        .name("gif-encoder".into())
        .spawn(move || {
            let mut writer = GifWriter::new(&opts.path, opts.max_width, opts.delay_cs);
            let mut busy = Duration::ZERO;
            for image in rx {
                if abandoned.load(Ordering::SeqCst) {
                    break;
                }
                let start = Instant::now();
                writer.push(&image)?;
                busy += start.elapsed();
            }
            if abandoned.load(Ordering::SeqCst) {
                // Dropping the writer removes its temporary file.
                return Err(RenderError::Thread("GIF abandoned".into()));
            }
            let start = Instant::now();
            writer.finish()?;
            Ok(busy + start.elapsed())
        })
        .map_err(|e| RenderError::Thread(format!("cannot start the GIF thread: {e}")))?;
    Ok((every, tx, handle))
}

impl std::fmt::Debug for FrameSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FrameSink")
            .field("threads", &self.threads)
            .finish_non_exhaustive()
    }
}

impl FrameSink {
    /// `threads` encoder threads (at least 1) with `queue` frames waiting at most.
    pub fn new(
        threads: usize,
        queue: usize,
        gif: Option<GifOptions>,
    ) -> Result<FrameSink, RenderError> {
        let threads = threads.max(1);
        let (jobs, rx) = mpsc::sync_channel::<Job>(queue.max(1));
        let rx = Arc::new(Mutex::new(rx));
        let (err_tx, errors) = mpsc::channel();
        let encode_nanos = Arc::new(AtomicU64::new(0));
        let written = Arc::new(AtomicU64::new(0));
        let mut workers = Vec::with_capacity(threads);
        for i in 0..threads {
            let counters = (encode_nanos.clone(), written.clone());
            workers.push(spawn_encoder(i, rx.clone(), err_tx.clone(), counters)?);
        }
        let abandoned = Arc::new(AtomicBool::new(false));
        let gif = gif
            .map(|opts| spawn_gif(opts, abandoned.clone()))
            .transpose()?;
        Ok(FrameSink {
            jobs: Some(jobs),
            workers,
            errors,
            encode_nanos,
            written,
            gif,
            abandoned,
            blocked: Duration::ZERO,
            threads,
        })
    }

    /// Queues frame `k` for writing to `path` (waits while the queue is full). Returns
    /// the first error an encoder thread has met so far, if any.
    pub fn push(&mut self, k: u64, path: PathBuf, image: Image) -> Result<(), RenderError> {
        if let Ok(e) = self.errors.try_recv() {
            return Err(e);
        }
        let image = Arc::new(image);
        let start = Instant::now();
        if let Some((every, tx, _)) = &self.gif
            && k.is_multiple_of(*every)
            && tx.send(image.clone()).is_err()
        {
            return Err(self.gif_failure());
        }
        let sent = match &self.jobs {
            Some(jobs) => jobs.send(Job { path, image }).is_ok(),
            None => false,
        };
        self.blocked += start.elapsed();
        if !sent {
            return Err(self
                .errors
                .try_recv()
                .unwrap_or_else(|_| RenderError::Thread("the encoder threads stopped".into())));
        }
        Ok(())
    }

    /// Feeds frame `k`, which is not written again (a frame a resumed run keeps), to
    /// the GIF, in its place among the frames pushed.
    pub fn keep(&mut self, k: u64, image: Image) -> Result<(), RenderError> {
        if let Some((every, tx, _)) = &self.gif
            && k.is_multiple_of(*every)
            && tx.send(Arc::new(image)).is_err()
        {
            return Err(self.gif_failure());
        }
        Ok(())
    }

    /// Whether frame `k` goes into the GIF.
    pub fn wants_for_gif(&self, k: u64) -> bool {
        self.gif
            .as_ref()
            .is_some_and(|(every, _, _)| k.is_multiple_of(*every))
    }

    /// Stops (an interrupted run): the frames queued (a few: the queue is bounded) are
    /// still written whole, the GIF is abandoned. Returns the frames written.
    pub fn cancel(self) -> u64 {
        let written = self.written.clone();
        drop(self);
        written.load(Ordering::SeqCst)
    }

    /// The GIF thread's error after it stopped early.
    fn gif_failure(&mut self) -> RenderError {
        match self.gif.take() {
            Some((_, tx, handle)) => {
                drop(tx);
                match handle.join() {
                    Ok(Err(e)) => e,
                    _ => RenderError::Thread("the GIF thread stopped".into()),
                }
            }
            None => RenderError::Thread("the GIF thread stopped".into()),
        }
    }

    /// Waits for every queued frame, then completes the GIF unless a frame failed;
    /// returns the first error or the threads' statistics. Dropping the sink instead
    /// (or [`FrameSink::cancel`]) abandons the GIF (its temporary file is removed) but
    /// still finishes the frames already queued.
    pub fn finish(mut self) -> Result<SinkStats, RenderError> {
        self.jobs = None;
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
        if let Ok(e) = self.errors.try_recv() {
            // A frame failed: the GIF is abandoned when `self` drops.
            return Err(e);
        }
        let gif = match self.gif.take() {
            Some((_, tx, handle)) => {
                drop(tx);
                match handle.join() {
                    Ok(r) => r?,
                    Err(_) => return Err(RenderError::Thread("the GIF thread panicked".into())),
                }
            }
            None => Duration::ZERO,
        };
        Ok(SinkStats {
            written: self.written.load(Ordering::SeqCst),
            encode: Duration::from_nanos(self.encode_nanos.load(Ordering::Relaxed)),
            gif,
            blocked: self.blocked,
            threads: self.threads,
        })
    }
}

impl Drop for FrameSink {
    /// A sink dropped without [`FrameSink::finish`] (an error elsewhere, a cancelled
    /// run): frames already queued are still written whole, the GIF is abandoned and
    /// leaves no file; every thread is joined so nothing is left half-written when the
    /// process exits.
    fn drop(&mut self) {
        self.abandoned.store(true, Ordering::SeqCst);
        self.jobs = None;
        if let Some((_, tx, handle)) = self.gif.take() {
            drop(tx);
            let _ = handle.join();
        }
        for w in self.workers.drain(..) {
            let _ = w.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gif_timing_stays_representable() {
        let g = GifOptions::for_fps(PathBuf::from("a.gif"), 60.0, 480);
        assert_eq!((g.every, g.delay_cs), (3, 5));
        let g = GifOptions::for_fps(PathBuf::from("a.gif"), 24.0, 480);
        assert_eq!((g.every, g.delay_cs), (1, 4));
    }

    #[test]
    fn frame_names_are_zero_padded() {
        assert_eq!(frame_file_name(0), "frame_00000.png");
        assert_eq!(frame_file_name(123), "frame_00123.png");
    }
}
