"""A wedge on the cluster: each variant's frames equal `exploder render` of the scene file the
wedge wrote, and the contact sheets (one tile per variant) equal a local `exploder wedge`."""

from __future__ import annotations

from pathlib import Path

from conftest import BALL, farm, files, run

VARY = ["--vary", "ground.friction=0.2,0.5,0.8"]
TINY = ["--frames", "10", "--size", "64x48"]
VARIANTS = ["ground.friction=0.2", "ground.friction=0.5", "ground.friction=0.8"]


def test_wedge_equals_separate_renders_and_a_local_wedge(
    cluster: str, exploder: str, tmp_path: Path
) -> None:
    out = tmp_path / "farm"
    done = farm(
        "wedge",
        BALL,
        *VARY,
        "-o",
        str(out),
        "--chunk",
        "5",
        "--address",
        cluster,
        "--exploder",
        exploder,
        *TINY,
    )
    assert done.returncode == 0, done.stderr
    # Frame 0 of each variant comes from the wedge itself, the other 9 from 2 chunks each.
    assert "frames 27/27 · chunks 0 running, 6 done, 0 failed of 6" in done.stderr
    assert "(3 × 1 tiles)" in done.stdout
    assert sorted(p.name for p in out.iterdir() if p.is_dir()) == VARIANTS
    for v in VARIANTS:
        alone = tmp_path / "alone" / v
        run(exploder, "render", str(out / v / "scene.toml"), "-o", str(alone), *TINY)
        frames = files(alone)
        assert len(frames) == 10
        got = files(out / v)
        assert got.pop("scene.toml").startswith(b"")
        assert got == frames, v
    local = tmp_path / "local"
    run(exploder, "wedge", BALL, *VARY, "-o", str(local), *TINY)
    sheets = {k: b for k, b in files(local).items() if k.startswith("sheet_")}
    assert len(sheets) == 10
    assert {k: b for k, b in files(out).items() if k.startswith("sheet_")} == sheets
    assert files(out) == files(local)
