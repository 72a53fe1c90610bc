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

/// The standard output of `o`.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// The standard error of `o`.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The one-line JSON that `o`, which must have succeeded, printed.
pub fn success_json(o: &Output) -> serde_json::Value {
    assert!(o.status.success(), "{}", stderr(o));
    serde_json::from_str(stdout(o).trim()).expect("one JSON object on stdout")
}

/// `o` failed as bad user input does: exit code 2 and `error: <file>: …` naming `what`,
/// no panic.
pub fn assert_user_error(o: &Output, file: &str, what: &str) {
    let err = stderr(o);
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
