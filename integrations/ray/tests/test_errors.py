"""Bad input is refused before anything runs, with a clear message and a non-zero exit."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from conftest import BALL, farm, free_port

SMALL = ["--frames", "12", "--size", "160x90"]


def test_unreachable_address(exploder: str, tmp_path: Path) -> None:
    address = f"127.0.0.1:{free_port()}"
    done = farm(
        "render",
        BALL,
        "-o",
        str(tmp_path / "o"),
        "--address",
        address,
        "--exploder",
        exploder,
        *SMALL,
        timeout=30,
    )
    assert done.returncode == 2
    assert done.stderr.startswith(f"error: --address {address}: cannot reach a Ray cluster there")
    assert not (tmp_path / "o").exists()


def test_output_under_a_file(exploder: str, tmp_path: Path) -> None:
    (tmp_path / "file").write_text("")
    out = tmp_path / "file" / "o"
    done = farm("render", BALL, "-o", str(out), "--exploder", exploder, *SMALL, timeout=30)
    assert done.returncode == 2
    assert done.stderr.startswith(f"error: {out}: the output folder is not writable (")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_read_only_output(exploder: str, tmp_path: Path) -> None:
    out = tmp_path / "ro"
    out.mkdir()
    out.chmod(0o555)
    done = farm("render", BALL, "-o", str(out), "--exploder", exploder, *SMALL, timeout=30)
    assert done.returncode == 2
    assert done.stderr.startswith(f"error: {out}: the output folder is not writable (")


def test_exploder_error_is_shown_once(cluster: str, exploder: str, tmp_path: Path) -> None:
    done = farm(
        "render",
        BALL,
        "-o",
        str(tmp_path / "o"),
        "--exploder",
        exploder,
        "--chunk",
        "4",
        "--frames",
        "12",
        "--size",
        "0x0",
        "--address",
        cluster,
        timeout=60,
    )
    assert done.returncode == 1
    error = 'error: --size: each side must be 1 to 16384 pixels, got "0x0"\n'
    assert done.stderr.count(error) == 1
    assert "(in render ball_collision frames 0-3, render ball_collision frames 4-7, " in done.stderr
    assert "error: 3 of 3 chunks failed (0 completed)" in done.stderr


def test_missing_binary(tmp_path: Path) -> None:
    done = farm("render", BALL, "-o", str(tmp_path / "o"), "--exploder", "/nonexistent/exploder")
    assert done.returncode == 2
    assert "no exploder binary there or on PATH" in done.stderr


def test_wedge_bad_vary_key(exploder: str, tmp_path: Path) -> None:
    done = farm(
        "wedge",
        BALL,
        "--vary",
        "ground.nope=1,2",
        "-o",
        str(tmp_path / "o"),
        "--exploder",
        exploder,
        *SMALL,
        timeout=30,
    )
    assert done.returncode == 1
    assert "error: " in done.stderr and "ground.nope" in done.stderr
    assert list((tmp_path / "o").iterdir()) == []
