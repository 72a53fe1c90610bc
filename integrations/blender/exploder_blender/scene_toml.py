"""The scene TOML the Explode panel writes (keys and defaults: the README's "Scene
files", docs/model.md §2 and §6). No bpy here."""

from __future__ import annotations

import math
import struct
from dataclasses import dataclass

# The bomb defaults of docs/model.md §2: start t, duration ε, attenuation a, b, c, expansion p.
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
    """One `[[bomb]]`: position (Y up) and the model's parameters by their symbols."""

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
    """A TOML float: the shortest text of Blender's float32 value (0.3, not
    0.30000001192092896), which exploder reads back to the same float32. TOML spells
    infinities `inf`; NaN passes through for exploder to refuse with its message."""
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if math.isnan(x):
        return "nan"
    want = struct.pack("<f", x)
    text = repr(float(x))
    for digits in range(1, 10):
        short = f"{x:.{digits}g}"
        if struct.pack("<f", float(short)) == want:
            text = repr(float(short))  # 10.0, not 1e+01
            break
    return text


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
