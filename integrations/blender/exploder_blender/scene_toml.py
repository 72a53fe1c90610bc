"""The scene TOML the Explode panel writes (keys and defaults: the README's "Scene
files", SPEC §6). No bpy here."""

from __future__ import annotations

import math
from dataclasses import dataclass

# The SPEC's bomb defaults: start t, duration ε, attenuation a, b, c, expansion p.
BOMB_DEFAULTS: dict[str, float] = {"t": 0.0, "ε": 0.4, "a": 1.0, "b": 0.0, "c": 0.05, "p": 4.0}
BOMB_KEYS: dict[str, str] = {
    "t": "start",
    "ε": "duration",
    "a": "a",
    "b": "b",
    "c": "c",
    "p": "expansion",
}


@dataclass
class Bomb:
    """One `[[bomb]]`: position (Y up) and the SPEC's parameters by their symbols."""

    position: tuple[float, float, float]
    params: dict[str, float]


@dataclass
class Scene:
    mesh: str
    subdivision: int
    fps: float
    duration: float
    bombs: list[Bomb]
    rotation: bool = False
    gravity: float = 0.0
    ground: float | None = None


def _num(x: float) -> str:
    """A TOML float (TOML spells infinities `inf`; NaN passes through for exploder to
    refuse with its own message)."""
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if math.isnan(x):
        return "nan"
    return repr(float(x))


def _vec(v: tuple[float, float, float]) -> str:
    return "[" + ", ".join(_num(c) for c in v) + "]"


def _str(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def to_toml(s: Scene) -> str:
    """The scene file: world-space mesh (`normalize = false`), Y up."""
    out = [
        "# written by the Exploder Blender add-on (Blender's Z up is exploder's Y up)",
        "[mesh]",
        f"path = {_str(s.mesh)}",
        f"subdivision = {int(s.subdivision)}",
        "normalize = false",
        "",
        "[simulation]",
        f"fps = {_num(s.fps)}",
        f"duration = {_num(s.duration)}",
    ]
    for b in s.bombs:
        out += ["", "[[bomb]]", f"position = {_vec(b.position)}"]
        for sym, key in BOMB_KEYS.items():
            out.append(f"{key} = {_num(b.params.get(sym, BOMB_DEFAULTS[sym]))}")
    if s.rotation or s.gravity:
        out += ["", "[physics]", f"rotation = {'true' if s.rotation else 'false'}"]
        out.append(f"gravity = {_vec((0.0, -s.gravity, 0.0))}")
    if s.ground is not None:
        out += ["", "[ground]", f"height = {_num(s.ground)}"]
    return "\n".join(out) + "\n"
