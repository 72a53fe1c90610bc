//! Standard output for reports and tables. `outln!` panics when the reader has gone
//! (`exploder info scene.toml | head`); [`outln!`] instead ends the program the way a
//! Unix tool ends on a closed pipe, and reports any other write error.

use std::fmt;
use std::io::{self, Write};

/// `outln!` that survives a closed pipe: see the module docs.
#[macro_export]
macro_rules! outln {
    () => {
        $crate::out::line(format_args!(""))
    };
    ($($arg:tt)*) => {
        $crate::out::line(format_args!($($arg)*))
    };
}

/// Writes `args` and a newline to stdout. A closed pipe ends the process as its
/// default `SIGPIPE` action would (status 0 where there are no signals); any other
/// error ends it with `error: stdout: …` and status 1.
pub fn line(args: fmt::Arguments<'_>) {
    let mut out = io::stdout().lock();
    let written = out
        .write_fmt(args)
        .and_then(|()| out.write_all(b"\n"))
        .and_then(|()| out.flush());
    match written {
        Ok(()) => {}
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => reader_gone(),
        Err(e) => {
            eprintln!("error: stdout: {e}");
            std::process::exit(1);
        }
    }
}

/// Ends the process because nobody reads its output any more.
fn reader_gone() -> ! {
    #[cfg(unix)]
    {
        // Rust ignores SIGPIPE at start-up; restoring and raising it gives the shell
        // what it gets from `cat`, so `set -o pipefail` scripts see the usual 141.
        let _ = signal_hook::low_level::emulate_default_handler(signal_hook::consts::SIGPIPE);
    }
    std::process::exit(0)
}
