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

/// A usage error (exit 2) whose message starts with `error: ` and contains `needle`.
pub fn assert_usage_error(o: &Output, needle: &str) {
    assert_eq!(o.status.code(), Some(2), "{}", text(o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.starts_with("error: ") && err.contains(needle),
        "{needle}: {}",
        text(o)
    );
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

/// Starts `bin export` of the debris scene for far more frames than it reaches (CPU
/// engine, flat) into `out`, sends SIGINT once the output's temporary file holds bytes
/// (past one write buffer), and waits for it to exit.
pub fn interrupted_debris_export(bin: &str, out: &std::path::Path) -> Output {
    let scene = repo_root().join("assets/scenes/debris.toml");
    let mut child = Command::new(bin)
        .args(["export", &scene.display().to_string(), "-o"])
        .arg(out)
        .args(["--engine", "cpu", "--frames", "20000", "--thickness", "0"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("exploder starts");
    let name = out.file_name().expect("a file name").to_string_lossy();
    let dir = out.parent().expect("a folder");
    let tmp = dir.join(format!(".{name}.tmp-{}", child.id()));
    let start = std::time::Instant::now();
    while std::fs::metadata(&tmp).map_or(0, |m| m.len()) == 0 {
        assert!(child.try_wait().expect("waits").is_none(), "ended early");
        assert!(start.elapsed().as_secs() < 120, "nothing written");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(sent.success());
    child.wait_with_output().expect("exploder ends")
}
