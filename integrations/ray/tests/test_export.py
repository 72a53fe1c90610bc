"""A chunked export on the cluster: one file per chunk, `<stem>_<A>-<B>.<ext>`, each equal to
`exploder export --start-frame A --end-frame B` of the same name."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import BALL, farm, files, run

FRAMES = ["--frames", "12"]


@pytest.mark.parametrize("fmt", ["gltf", "pc2"])
def test_chunked_export_equals_range_exports(
    cluster: str, exploder: str, tmp_path: Path, fmt: str
) -> None:
    out = tmp_path / "farm"
    done = farm(
        "export",
        BALL,
        "-o",
        str(out),
        "--chunk",
        "5",
        "--format",
        fmt,
        "--address",
        cluster,
        "--exploder",
        exploder,
        *FRAMES,
    )
    assert done.returncode == 0, done.stderr
    ext = "glb" if fmt == "gltf" else "pc2"
    alone = tmp_path / "alone"
    alone.mkdir()
    for a, b in [(0, 4), (5, 9), (10, 11)]:
        name = f"ball_collision_{a:05}-{b:05}.{ext}"
        run(
            exploder,
            "export",
            BALL,
            "-o",
            str(alone / name),
            "--format",
            fmt,
            *FRAMES,
            "--start-frame",
            str(a),
            "--end-frame",
            str(b),
        )
    expected = files(alone)
    assert len(expected) == (3 if fmt == "gltf" else 9)  # pc2: with its OBJ and MTL
    assert files(out) == expected
