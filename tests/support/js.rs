//! The JavaScript clients of the export tests (`tests/js/`: the Khronos glTF validator
//! and three.js under node). Missing node or packages fail the test, never skip it:
//! CI installs them (`.ci/run`); when only the packages are missing the tests run
//! `npm ci` in `tests/js` once themselves, so `cargo test --workspace` needs just node
//! and npm.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use crate::cli::text;
use crate::gpu::repo_root;

/// `tests/js`, after checking that node and its packages are there (panics with how
/// to install them otherwise).
pub fn js_dir() -> PathBuf {
    let dir = repo_root().join("tests/js");
    let node = Command::new("node").arg("--version").output();
    assert!(
        node.as_ref().is_ok_and(|o| o.status.success()),
        "node is missing ({node:?}): install nodejs and npm (Debian: apt-get install nodejs npm), \
         then run `npm ci` in tests/js"
    );
    static INSTALLED: OnceLock<()> = OnceLock::new();
    INSTALLED.get_or_init(|| {
        if !dir.join("node_modules").is_dir() {
            let npm = Command::new("npm")
                .args(["ci", "--no-audit", "--no-fund"])
                .current_dir(&dir)
                .output();
            assert!(
                npm.as_ref().is_ok_and(|o| o.status.success()),
                "`npm ci` in {} failed: {npm:?}",
                dir.display()
            );
        }
    });
    for package in ["three", "gltf-validator"] {
        assert!(
            dir.join("node_modules").join(package).is_dir(),
            "the npm package {package} is missing: run `npm ci` in {}",
            dir.display()
        );
    }
    dir
}

/// Runs `node SCRIPT ARGS…` in `tests/js`.
pub fn node(script: &str, args: &[&Path]) -> Output {
    let dir = js_dir();
    Command::new("node")
        .arg(dir.join(script))
        .args(args)
        .current_dir(&dir)
        .output()
        .expect("node runs")
}

/// The Khronos validator reports 0 errors and 0 warnings on each of `files`.
pub fn validates_cleanly(files: &[PathBuf]) {
    let paths: Vec<&Path> = files.iter().map(PathBuf::as_path).collect();
    let o = node("validate.mjs", &paths);
    assert!(o.status.success(), "{}", text(&o));
    let reports: Vec<serde_json::Value> = String::from_utf8_lossy(&o.stdout)
        .lines()
        .map(|l| serde_json::from_str(l).expect("one JSON report per line"))
        .collect();
    assert_eq!(reports.len(), files.len(), "{}", text(&o));
    for r in &reports {
        assert_eq!(
            (&r["errors"], &r["warnings"]),
            (&0.into(), &0.into()),
            "{r}"
        );
    }
}
