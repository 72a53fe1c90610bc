"""A real local Ray cluster for the tests: a head node and a second worker node on this
machine, one CPU each, started once per test session and stopped after with `ray stop --force`
(which stops every Ray process on this machine: do not run the tests beside a Ray you need).

The exploder binary is EXPLODER_BIN (the Rust test `tests/ray_runner.rs` passes the one Cargo
built), else `exploder` on PATH.
"""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
BALL = str(REPO / "assets/scenes/ball_collision.toml")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def ray_env() -> dict[str, str]:
    env = dict(os.environ)
    env.pop("RAY_ADDRESS", None)
    # A cluster of this machine only: no token to hand around, no usage report.
    env["RAY_AUTH_MODE"] = "disabled"
    env["RAY_USAGE_STATS_ENABLED"] = "0"
    return env


@pytest.fixture(scope="session")
def exploder() -> str:
    found = os.environ.get("EXPLODER_BIN") or shutil.which("exploder")
    assert found, "set EXPLODER_BIN to the exploder binary, or put exploder on PATH"
    return found


@pytest.fixture(scope="session")
def cluster(request: pytest.FixtureRequest) -> str:
    """The head's address, HOST:PORT, with two nodes of one CPU each."""
    ray = str(Path(sys.executable).parent / "ray")
    env = ray_env()
    port = free_port()
    address = f"127.0.0.1:{port}"
    common = ["--num-cpus", "1", "--object-store-memory", "100000000", "--disable-usage-stats"]

    def stop() -> None:
        subprocess.run([ray, "stop", "--force"], env=env, capture_output=True, check=False)

    request.addfinalizer(stop)
    head = [ray, "start", "--head", "--port", str(port), "--include-dashboard=false", *common]
    worker = [ray, "start", "--address", address, *common]
    for argv in (head, worker):
        done = subprocess.run(argv, env=env, capture_output=True, text=True, timeout=120)
        assert done.returncode == 0, done.stdout + done.stderr
    return address


def farm(*args: str, timeout: float = 150) -> subprocess.CompletedProcess[str]:
    """`python -m exploder_farm ARGS…`, as a user runs it."""
    return subprocess.run(
        [sys.executable, "-m", "exploder_farm", *args],
        env=ray_env(),
        capture_output=True,
        text=True,
        timeout=timeout,
        cwd=REPO,
    )


def run(*argv: str) -> subprocess.CompletedProcess[str]:
    done = subprocess.run(list(argv), capture_output=True, text=True, timeout=150, cwd=REPO)
    assert done.returncode == 0, done.stdout + done.stderr
    return done


def files(folder: Path) -> dict[str, bytes]:
    """Every file under `folder` (relative path → bytes)."""
    return {
        str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
    }
