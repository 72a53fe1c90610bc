//! The web build's site for browser tests: `scripts/build-web.sh` once per test process
//! (cargo's incremental build makes a rerun cheap), with its own cargo target folder so
//! that it never waits on the lock of the `cargo test` that runs it.

use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

use crate::cli::text;
use crate::gpu::{in_ci, repo_root};

/// `target/web`, freshly built; None with a skip notice outside CI when the web toolchain
/// (`wasm-bindgen`, the wasm target) is missing. Panics in CI without it.
pub fn site() -> Option<PathBuf> {
    static BUILT: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    let built = BUILT.get_or_init(|| {
        let root = repo_root();
        let o = Command::new("bash")
            .arg(root.join("scripts/build-web.sh"))
            .env("CARGO_TARGET_DIR", root.join("target/web-cargo"))
            .current_dir(&root)
            .output()
            .map_err(|e| format!("scripts/build-web.sh did not start: {e}"))?;
        if o.status.success() {
            Ok(root.join("target/web"))
        } else {
            Err(format!("scripts/build-web.sh failed: {}", text(&o)))
        }
    });
    match built {
        Ok(dir) => Some(dir.clone()),
        Err(e) if in_ci() => panic!("CI=true and the web site does not build: {e}"),
        Err(e) => {
            eprintln!("SKIPPED: the web site does not build here ({e})");
            None
        }
    }
}
