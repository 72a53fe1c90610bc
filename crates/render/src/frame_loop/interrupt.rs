//! SIGINT and SIGTERM as a request to stop a frame loop cleanly: the handlers only
//! record the signal, and the loop checks it before each frame (through
//! [`super::FrameProgress::cancelled`]), so finished frames stay whole and no temporary
//! file is left. A second signal ends the process at once (the default action), for
//! when a clean stop is not wanted. Installed by the programs that run a frame loop
//! (`exploder render`, the viewer's export), never by the library on its own.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use signal_hook::consts::{SIGINT, SIGTERM};

/// The signals that stop a frame loop, and whether one has arrived.
#[derive(Clone, Debug)]
pub struct Interrupt {
    /// The first stopping signal's number, 0 while none has arrived.
    signal: Arc<AtomicUsize>,
}

impl Interrupt {
    /// Installs the handlers (again per call: install once per process). Also catches
    /// SIGXFSZ, so that a write past the file-size limit (`ulimit -f`) fails with EFBIG
    /// and is reported like any other write error instead of killing the process.
    pub fn install() -> std::io::Result<Interrupt> {
        let signal = Arc::new(AtomicUsize::new(0));
        let armed = Arc::new(AtomicBool::new(false));
        for sig in [SIGINT, SIGTERM] {
            // Registered first, so it runs before this signal arms it: only a second
            // signal takes the default action (and so the first one's number stays).
            signal_hook::flag::register_conditional_default(sig, armed.clone())?;
            signal_hook::flag::register(sig, armed.clone())?;
            signal_hook::flag::register_usize(sig, signal.clone(), sig as usize)?;
        }
        #[cfg(unix)]
        signal_hook::flag::register(
            signal_hook::consts::SIGXFSZ,
            Arc::new(AtomicBool::new(false)),
        )?;
        Ok(Interrupt { signal })
    }

    /// The signal that asked to stop (`SIGINT` = 2, `SIGTERM` = 15), if one arrived.
    pub fn signal(&self) -> Option<i32> {
        match self.signal.load(Ordering::SeqCst) {
            0 => None,
            s => i32::try_from(s).ok(),
        }
    }

    /// True once a stopping signal has arrived.
    pub fn stopped(&self) -> bool {
        self.signal().is_some()
    }

    /// The exit status of a run stopped by `signal`: 128 + its number (130 for
    /// SIGINT, 143 for SIGTERM), as shells report a process killed by it.
    pub fn exit_code(signal: i32) -> u8 {
        u8::try_from(128 + signal).unwrap_or(1)
    }

    /// The signal's name: `SIGINT`, `SIGTERM`.
    pub fn name(signal: i32) -> &'static str {
        signal_hook::low_level::signal_name(signal).unwrap_or("a signal")
    }
}
