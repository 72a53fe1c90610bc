//! The `exploder` command line as a library: [`main`] parses the arguments and runs a
//! subcommand. The `exploder` binary is a one-line wrapper around it, and so is the
//! end-to-end test binary in `tests/`, which Cargo cannot otherwise point at.
//!
//! Errors caused by user input (a missing file, a malformed mesh, a scene value docs/model.md §6
//! rejects) print `error: <file>: <what is wrong>` and exit with code 2; other failures
//! (no GPU, a device lost, a write error) exit with code 1; a render stopped by SIGINT
//! or SIGTERM exits with 130 or 143.

#[macro_use]
pub mod out;
pub mod bench;
pub mod bench_scene;
pub mod engine_args;
pub mod export;
pub mod frames;
pub mod info;
pub mod load_args;
pub mod obj_dump;
pub mod render_cmd;
pub mod simulate;
pub mod usage;
pub mod wedge;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Make 3D meshes explode: fragments, bombs, a ball, on the CPU or the GPU.
#[derive(Parser, Debug)]
#[command(name = "exploder", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a scene and print a summary (fragments, bombs, steps, speed).
    Simulate(simulate::SimulateArgs),
    /// Render a scene headless to PNG frames (and a GIF).
    Render(render_cmd::RenderArgs),
    /// Export the animation as glTF 2.0 (.glb, or .gltf plus .bin) for three.js and
    /// game engines, or as a PC2/MDD point cache plus OBJ base mesh for Blender, Maya,
    /// 3ds Max and Houdini.
    Export(export::ExportArgs),
    /// Open the interactive viewer.
    View(ViewArgs),
    /// Measure CPU and GPU fragment-steps per second on a synthetic scene.
    Bench(bench::BenchArgs),
    /// Show what loading a mesh or scene finds.
    Info(info::InfoArgs),
    /// Render a scene once per combination of swept values (--vary KEY=V1,V2,…), with
    /// a labelled contact sheet per frame.
    Wedge(wedge::WedgeArgs),
}

/// Arguments of `exploder view`.
#[derive(clap::Args, Debug)]
struct ViewArgs {
    /// Scene file to open (default: assets/scenes/two_bombs.toml).
    scene: Option<PathBuf>,
    /// Draw this many frames, then exit with code 0 (for smoke tests).
    #[arg(long, value_name = "N")]
    exit_after_frames: Option<u64>,
    /// Graphics backend: vulkan, gl, metal or dx12 (default: WGPU_BACKEND, else the best).
    #[arg(long)]
    backend: Option<String>,
}

/// Where `XDG_RUNTIME_DIR` points when it was unset: a path that does not exist.
const NO_RUNTIME_DIR: &str = "/nonexistent/exploder-no-wayland";

/// libwayland, which the drivers probe while wgpu enumerates adapters, prints
/// `error: XDG_RUNTIME_DIR is invalid or not set in the environment.` when that
/// variable is unset (servers, containers, CI), which reads like one of our errors.
/// Without `WAYLAND_DISPLAY` there is no compositor to reach anyway; pointing the
/// variable at a path that does not exist makes the probe fail quietly instead.
fn quiet_wayland_probe() {
    if std::env::var_os("XDG_RUNTIME_DIR").is_some()
        || std::env::var_os("WAYLAND_DISPLAY").is_some()
    {
        return;
    }
    #[allow(unsafe_code)]
    // SAFETY: called first thing in `main`, before this process starts any thread, so
    // nothing can read the environment concurrently.
    unsafe {
        std::env::set_var("XDG_RUNTIME_DIR", NO_RUNTIME_DIR);
    }
}

/// Runs the command line with the process arguments; returns the exit code.
pub fn main() -> ExitCode {
    quiet_wayland_probe();
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Simulate(a) => simulate::run(a),
        Command::Render(a) => render_cmd::run(a),
        Command::Export(a) => export::run(a),
        Command::View(a) => exploder_viewer::run(exploder_viewer::ViewOptions {
            scene: a.scene.clone(),
            exit_after_frames: a.exit_after_frames,
            backend: a.backend.clone(),
        })
        .map_err(anyhow::Error::from),
        Command::Bench(a) => bench::run(a),
        Command::Info(a) => info::run(a),
        Command::Wedge(a) => wedge::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            if let Some(i) = e.downcast_ref::<render_cmd::Interrupted>() {
                eprintln!("exploder: {i}");
                return ExitCode::from(i.exit_code());
            }
            if let Some(code) = e
                .downcast_ref::<export::ExportError>()
                .and_then(|x| x.signal_exit_code())
            {
                eprintln!("exploder: {e}");
                return ExitCode::from(code);
            }
            eprintln!("error: {}", error_chain(&e));
            if is_user_error(&e) {
                ExitCode::from(2)
            } else {
                ExitCode::from(1)
            }
        }
    }
}

/// The error and its causes on one line, without repeating a cause that the message
/// already contains.
fn error_chain(e: &anyhow::Error) -> String {
    let mut out = e.to_string();
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !out.contains(&c) {
            out.push_str(": ");
            out.push_str(&c);
        }
    }
    out
}

/// Errors caused by the user's files or arguments (exit code 2).
fn is_user_error(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<exploder_sim::SimError>().is_some()
            || c.downcast_ref::<usage::UsageError>().is_some()
            || matches!(
                c.downcast_ref::<export::ExportError>(),
                Some(export::ExportError::TooLarge { .. })
            )
    })
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory as _;

    /// clap's own checks of every subcommand, the `mut_arg` wordings of the shared
    /// option groups included (a name that matches no option panics here).
    #[test]
    fn the_command_line_is_well_formed() {
        super::Cli::command().debug_assert();
    }
}
