//! The viewer without the `exploder` command line, for measurements:
//!
//! ```text
//! cargo run --release -p exploder-viewer --example viewer -- [SCENE] [--frames N] [--play] [--stats] [--backend B] [--msaa 1|4] [--loop]
//! ```
//!
//! `--frames N` closes after N frames, `--play` starts playing, `--stats` prints the
//! frame-time summary on exit.

use std::path::PathBuf;
use std::process::ExitCode;

use exploder_viewer::{AppConfig, ViewOptions, run_with};

fn main() -> ExitCode {
    let mut opts = ViewOptions::default();
    let mut config = AppConfig::default();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--frames" => opts.exit_after_frames = args.next().and_then(|n| n.parse().ok()),
            "--play" => config.autoplay = true,
            "--loop" => config.looping = true,
            "--stats" => config.print_stats = true,
            "--backend" => opts.backend = args.next(),
            "--msaa" => config.msaa = args.next().and_then(|n| n.parse().ok()),
            other => opts.scene = Some(PathBuf::from(other)),
        }
    }
    config.exit_after_frames = opts.exit_after_frames;
    match run_with(opts, config) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
