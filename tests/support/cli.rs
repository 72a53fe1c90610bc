//! Running the `exploder` binary in end-to-end tests. `CARGO_BIN_EXE_*` exists only in
//! the test targets, so each passes its binary's path in.

use std::process::{Command, Output};

use crate::gpu::repo_root;

/// Runs `bin ARGS…` in the repository root and waits for it.
pub fn run_in_root(bin: &str, args: &[&str]) -> Output {
    Command::new(bin)
        .args(args)
        .current_dir(repo_root())
        .output()
        .expect("the exploder binary runs")
}

/// The exit code, stdout and stderr of `o`, for assertion messages.
pub fn text(o: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// `o` failed as bad user input does: exit code 2 and `error: <file>: …` naming `what`,
/// no panic.
pub fn assert_user_error(o: &Output, file: &str, what: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        o.status.code(),
        Some(2),
        "exit code 2 expected; stderr: {err}"
    );
    assert!(
        err.starts_with(&format!("error: {file}")),
        "names the file: {err}"
    );
    assert!(err.contains(what), "says what is wrong ({what}): {err}");
    assert!(
        !err.contains("panicked") && !err.contains("RUST_BACKTRACE"),
        "no panic: {err}"
    );
}
