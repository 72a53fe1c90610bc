"""Chunked renders on the local cluster equal one `exploder render`, byte for byte, also when
a chunk's process is killed with SIGKILL halfway through and Ray retries it with --resume."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import psutil
import pytest
from conftest import BALL, REPO, farm, files, ray_env, run

SMALL = ["--frames", "12", "--size", "160x90"]
# Long enough chunks (about a second or more each) that the test catches one mid-way.
KILL = ["--frames", "24", "--size", "320x180"]


def test_chunked_render_equals_one_run(cluster: str, exploder: str, tmp_path: Path) -> None:
    run(exploder, "render", BALL, "-o", str(tmp_path / "one"), *SMALL)
    out = tmp_path / "farm"
    done = farm(
        "render",
        BALL,
        "-o",
        str(out),
        "--chunk",
        "4",
        "--address",
        cluster,
        "--exploder",
        exploder,
        *SMALL,
    )
    assert done.returncode == 0, done.stderr
    assert "frames 12/12 · chunks 0 running, 3 done, 0 failed of 3" in done.stderr
    one = files(tmp_path / "one")
    assert len(one) == 12
    assert files(out) == one


def chunk_process(exploder: str, first_frame: int) -> psutil.Process | None:
    """The exploder process rendering the chunk that starts at `first_frame`."""
    for p in psutil.process_iter(["cmdline"]):
        cmd = p.info["cmdline"] or []
        starts = cmd[cmd.index("--start-frame") + 1] if "--start-frame" in cmd else None
        if cmd[:1] == [exploder] and starts == str(first_frame):
            return p
    return None


@pytest.mark.parametrize("victim", ["exploder", "ray-worker"])
def test_killed_chunk_is_retried_to_the_same_bytes(
    cluster: str, exploder: str, tmp_path: Path, victim: str
) -> None:
    run(exploder, "render", BALL, "-o", str(tmp_path / "one"), *KILL)
    out = tmp_path / "farm"
    argv = [
        sys.executable,
        "-m",
        "exploder_farm",
        "render",
        BALL,
        "-o",
        str(out),
        "--chunk",
        "12",
        "--address",
        cluster,
        "--exploder",
        exploder,
        *KILL,
    ]
    proc = subprocess.Popen(argv, env=ray_env(), cwd=REPO, stderr=subprocess.PIPE, text=True)
    # Mid-chunk: the chunk 12-23 has written its second frame and has ten to go.
    deadline = time.monotonic() + 120
    while not (out / "frame_00013.png").exists():
        assert proc.poll() is None and time.monotonic() < deadline, "the chunk never started"
        time.sleep(0.01)
    child = chunk_process(exploder, 12)
    assert child is not None
    victims = [child.parent(), child] if victim == "ray-worker" else [child]
    for p in victims:
        os.kill(p.pid, signal.SIGKILL)
    _, stderr = proc.communicate(timeout=150)
    assert proc.returncode == 0, stderr
    assert "1 chunks finished on a retry (--resume)" in stderr
    assert not (out / ".exploder_farm").exists()
    one = files(tmp_path / "one")
    assert len(one) == 24
    assert files(out) == one


def test_existing_frames_fail_on_the_worker_with_exploders_error(
    cluster: str, exploder: str, tmp_path: Path
) -> None:
    out = tmp_path / "farm"
    args = [
        "render",
        BALL,
        "-o",
        str(out),
        "--chunk",
        "6",
        "--address",
        cluster,
        "--exploder",
        exploder,
        *SMALL,
    ]
    assert farm(*args).returncode == 0
    again = farm(*args)
    assert again.returncode == 1
    # Exploder's own refusal, from the worker, and no retry of it.
    for first, last in [(0, 5), (6, 11)]:
        refusal = (
            f"error: {out}/frame_{first:05}.png: already exists (and 5 more of this run's "
            f"outputs); pass --overwrite to replace it\n  (in render ball_collision frames "
            f"{first}-{last})\n"
        )
        assert refusal in again.stderr
    assert "error: 2 of 2 chunks failed (0 completed)" in again.stderr
    assert "finished on a retry" not in again.stderr
    resumed = farm(*args, "--resume")
    assert resumed.returncode == 0, resumed.stderr
