//! The Ray runner (`integrations/ray`, Python) end to end: runs its pytest suite, which
//! starts a local two-node Ray cluster, against the exploder binary built here.
//!
//! The suite needs a Python with Ray and the `exploder-farm` package installed (`.ci/run`
//! makes a virtual environment): name its interpreter in `EXPLODER_RAY_PYTHON`. Without
//! it the test prints a notice and passes, except in CI (`CI=true`), where it fails.
#![allow(clippy::unwrap_used, missing_docs)]

use std::process::Command;

use exploder_tests::cli::{stdout, text};
use exploder_tests::gpu::{in_ci, repo_root};

/// The cases in integrations/ray/tests: all of them must run (one, a read-only folder,
/// skips as root, who can write into it).
const CASES: usize = 16;

/// `passed + skipped` of pytest's last line, `15 passed, 1 skipped in 67.14s`.
fn ran(summary: &str) -> usize {
    let words: Vec<&str> = summary
        .split([' ', ','])
        .filter(|w| !w.is_empty())
        .collect();
    words
        .windows(2)
        .filter(|w| w[1] == "passed" || w[1] == "skipped")
        .map(|w| w[0].parse::<usize>().unwrap())
        .sum()
}

#[test]
fn ray_runner_pytest_suite() {
    let Some(python) = std::env::var_os("EXPLODER_RAY_PYTHON") else {
        assert!(
            !in_ci(),
            "CI=true and EXPLODER_RAY_PYTHON is unset: name a Python with \
             `pip install -r integrations/ray/requirements-ci.txt ./integrations/ray`"
        );
        eprintln!(
            "SKIPPED: EXPLODER_RAY_PYTHON is unset (a Python with Ray and \
             ./integrations/ray installed runs integrations/ray/tests)"
        );
        return;
    };
    let out = Command::new(&python)
        .args(["-m", "pytest", "integrations/ray/tests", "-q"])
        // Nothing written into the source tree (pytest's cache).
        .args(["-p", "no:cacheprovider"])
        .env("EXPLODER_BIN", env!("CARGO_BIN_EXE_exploder-e2e"))
        .current_dir(repo_root())
        .output()
        .expect("EXPLODER_RAY_PYTHON runs");
    assert!(out.status.success(), "{}", text(&out));
    let report = stdout(&out);
    let summary = report.lines().last().unwrap_or_default();
    assert_eq!(ran(summary), CASES, "{}", text(&out));
    eprintln!("{report}");
}
