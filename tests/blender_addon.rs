//! The Blender add-on (`integrations/blender`) inside real Blenders: the test script
//! `integrations/blender/tests/run_tests.py` installs the add-on from the zip that
//! `scripts/build-blender-addon.sh` builds, imports PC2 and MDD exports of this build's
//! exploder (evaluated vertices equal to the cache's frames), explodes a mesh end to end,
//! and checks error reports and Cancel; `run_ui_tests.py` drives the Explode operator's
//! modal path (timer, progress, Esc, the Cancel button) and the panel's drawing in
//! Blender's UI under Xvfb.
//! `EXPLODER_BLENDER` names a `blender` binary (Debian 12's 3.4.1 in CI),
//! `EXPLODER_BPY_PYTHON` a Python with the `bpy` module (Blender 5.0, background only, so
//! no UI test). Without them (or without `xvfb-run` for the UI test) each test prints a
//! skip notice; under CI a missing one fails.
#![allow(missing_docs)]
#![allow(clippy::unwrap_used)]

use std::path::Path;
use std::process::Command;

use exploder_tests::cli::{stdout, text};
use exploder_tests::gpu::{in_ci, repo_root};

/// The cases in run_tests.py and run_ui_tests.py: all of them must pass.
const CASES: usize = 6;
const UI_CASES: usize = 4;

/// The client named by `var`, or None (skip) outside CI.
fn client(var: &str) -> Option<String> {
    match std::env::var(var) {
        Ok(v) if !v.is_empty() => Some(v),
        _ if in_ci() => panic!("CI=true and {var} is not set: .ci/run sets it"),
        _ => {
            eprintln!("SKIPPED: set {var} to run the Blender add-on tests");
            None
        }
    }
}

/// Builds the zip into `dir` and runs `program pre… SCRIPT -- …`, which must report
/// `cases` passed.
fn run_tests(program: &str, pre: &[&str], script: &str, cases: usize, dir: &Path) {
    let zip = dir.join("exploder_blender.zip");
    let build = Command::new("bash")
        .arg(repo_root().join("scripts/build-blender-addon.sh"))
        .arg(&zip)
        .output()
        .unwrap();
    assert!(build.status.success(), "{}", text(&build));
    // Blender installs add-ons into its user scripts folder: a fresh one, not $HOME's.
    let scripts = dir.join("user_scripts");
    std::fs::create_dir_all(&scripts).unwrap();
    let o = Command::new(program)
        .args(pre)
        .arg(repo_root().join("integrations/blender/tests").join(script))
        .arg("--")
        .arg("--exploder")
        .arg(env!("CARGO_BIN_EXE_exploder-e2e"))
        .arg("--zip")
        .arg(&zip)
        .arg("--work")
        .arg(dir.join("work"))
        .env("BLENDER_USER_SCRIPTS", &scripts)
        .current_dir(repo_root())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", text(&o));
    let summary = format!("{cases} passed, 0 failed");
    assert!(stdout(&o).contains(&summary), "{}", text(&o));
}

#[test]
fn addon_in_blender() {
    if let Some(blender) = client("EXPLODER_BLENDER") {
        let dir = tempfile::tempdir().unwrap();
        let pre = [
            "-b",
            "--factory-startup",
            "--python-exit-code",
            "1",
            "--python",
        ];
        run_tests(&blender, &pre, "run_tests.py", CASES, dir.path());
    }
}

#[test]
fn addon_in_bpy_module() {
    if let Some(python) = client("EXPLODER_BPY_PYTHON") {
        let dir = tempfile::tempdir().unwrap();
        run_tests(&python, &[], "run_tests.py", CASES, dir.path());
    }
}

#[test]
fn addon_modal_in_blender_ui() {
    let Some(blender) = client("EXPLODER_BLENDER") else {
        return;
    };
    let xvfb = Command::new("xvfb-run").arg("--help").output();
    if xvfb.is_err() {
        assert!(
            !in_ci(),
            "CI=true and xvfb-run is missing: .ci/run installs xvfb"
        );
        eprintln!("SKIPPED: xvfb-run is missing (Debian: apt-get install xvfb xauth)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let pre = [
        "-a",
        "-s",
        "-screen 0 1280x800x24",
        &blender,
        "--factory-startup",
        "--enable-event-simulate",
        "--python",
    ];
    run_tests("xvfb-run", &pre, "run_ui_tests.py", UI_CASES, dir.path());
}
