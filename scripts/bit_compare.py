#!/usr/bin/env python3
"""Byte-compare two `exploder` binaries on every shipped and test scene.

For each scene in assets/scenes/ and tests/scenes/, in a paper variant (no [physics],
no [ground]) and a rigid variant (rotation, mass ∝ area, gravity, drag and a ground),
both binaries run `simulate --dump-obj` on the CPU and the GPU engine, and `render`
three small frames; the OBJs (less comment lines) and PNGs must be the same bytes.

    python3 scripts/bit_compare.py OLD_BINARY NEW_BINARY [--until SECONDS]

Exits 1 if any output differs. Run with WGPU_BACKEND set for the GPU engine.
"""

from __future__ import annotations

import argparse
import filecmp
import re
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
RIGID = """
[physics]
rotation = true
mass = "area"
gravity = [0.0, -9.81, 0.0]
drag = 0.1
angular_drag = 1.0

[ground]
height = -0.73
restitution = 0.3
friction = 0.6
"""


def strip_sections(text: str, names: set[str]) -> str:
    """The scene without the top-level tables in `names`."""
    out: list[str] = []
    skip = False
    for line in text.splitlines():
        header = re.match(r"\s*\[\[?\s*([\w.]+)\s*\]\]?", line)
        if header:
            skip = header.group(1) in names
        if not skip:
            out.append(line)
    return "\n".join(out) + "\n"


def variants(scene: Path) -> dict[str, str]:
    text = scene.read_text()
    paper = strip_sections(text, {"physics", "ground"})
    return {"paper": paper, "rigid": paper + RIGID}


def run(cmd: list[str]) -> bool:
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        print(f"  FAILED {' '.join(cmd)}: {done.stderr.strip()[-300:]}")
    return done.returncode == 0


def obj_body(path: Path) -> list[str]:
    return [ln for ln in path.read_text().splitlines() if not ln.startswith("#")]


def compare(old: str, new: str, until: float, out: Path) -> int:
    scenes = sorted((ROOT / "assets/scenes").glob("*.toml"))
    scenes += sorted((ROOT / "tests/scenes").glob("*.toml"))
    bad = 0
    for scene in scenes:
        for kind, text in variants(scene).items():
            # Beside the original, so the scene's relative mesh paths still resolve.
            variant = scene.with_name(f"_bitcmp_{scene.stem}_{kind}.toml")
            variant.write_text(text)
            try:
                for engine in ("cpu", "gpu"):
                    name = f"{scene.stem}-{kind}-{engine}"
                    objs = [out / f"{name}-{tag}.obj" for tag in ("old", "new")]
                    pngs = [out / f"{name}-{tag}" for tag in ("old", "new")]
                    ok = True
                    for exe, obj, png in zip((old, new), objs, pngs):
                        ok &= run([exe, "simulate", str(variant), "--until", str(until),
                                   "--engine", engine, "--dump-obj", str(obj)])
                        ok &= run([exe, "render", str(variant), "-o", str(png),
                                   "--frames", "3", "--fps", "2", "--size", "160x90",
                                   "--engine", engine, "--overwrite"])
                    same_obj = ok and obj_body(objs[0]) == obj_body(objs[1])
                    frames = sorted(p.name for p in pngs[0].glob("*.png")) if ok else []
                    same_png = ok and frames == sorted(p.name for p in pngs[1].glob("*.png"))
                    same_png = same_png and all(
                        filecmp.cmp(pngs[0] / f, pngs[1] / f, shallow=False) for f in frames
                    )
                    verdict = "identical" if same_obj and same_png else "DIFFERENT"
                    bad += verdict != "identical"
                    print(f"{name}: obj {'same' if same_obj else 'DIFF'}, "
                          f"{len(frames)} frames {'same' if same_png else 'DIFF'}: {verdict}")
            finally:
                variant.unlink()
    return bad


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--until", type=float, default=1.0)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        bad = compare(args.old, args.new, args.until, Path(tmp))
    print(f"{bad} differing" if bad else "all identical")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
