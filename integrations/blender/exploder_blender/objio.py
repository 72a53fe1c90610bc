"""The OBJ + MTL base mesh of a point cache, read into flat arrays, and the OBJ the
Explode panel hands to exploder. No bpy here, so the parsing is testable anywhere.

The reader is ours, not Blender's importer: the cache's only contract is the vertex
order (`v` lines in file order), which this reader keeps by construction.
"""

from __future__ import annotations

import os
from array import array
from dataclasses import dataclass, field
from typing import Any

try:
    import numpy as np
except ImportError:  # Blender ships numpy; a build without it falls back to `array`.
    np = None


@dataclass
class Material:
    """One `newmtl` of an MTL file: `Kd`, `d` and `map_Kd` (absolute path or None)."""

    name: str
    color: tuple[float, float, float] = (0.8, 0.8, 0.8)
    alpha: float = 1.0
    texture: str | None = None


@dataclass
class ObjMesh:
    """Flat arrays of an OBJ: `co` (3 per vertex), `loops` (vertex index per corner),
    `loop_start`/`loop_total` per face, optional `uv` (2 per corner) and `normal`
    (3 per corner), and the material index of each face into `material_names`."""

    co: Any
    loops: Any
    loop_start: Any
    loop_total: Any
    uv: Any | None
    normal: Any | None
    face_material: Any
    material_names: list[str] = field(default_factory=list)
    mtllibs: list[str] = field(default_factory=list)

    @property
    def vertex_count(self) -> int:
        return len(self.co) // 3

    @property
    def face_count(self) -> int:
        return len(self.loop_start)


def _floats(lines: list[bytes]) -> Any:
    """Every number after the keyword of each line, as float32."""
    tokens = b" ".join(lines).split()
    out = array("f", map(float, tokens))
    return np.frombuffer(out, dtype=np.float32).copy() if np is not None else out


def _resolve(idx: Any, count: int) -> Any:
    """OBJ indices (1-based, negative from the end) to 0-based."""
    if np is not None:
        return np.where(idx < 0, idx + count, idx - 1).astype(np.int32)
    return array("i", (i + count if i < 0 else i - 1 for i in idx))


def _gather(src: Any, idx: Any, width: int) -> Any:
    """`src` rows (of `width` floats) at `idx`, flattened."""
    if np is not None:
        return src.reshape(-1, width)[idx].ravel()
    if len(idx) * width == len(src) and idx == array("i", range(len(idx))):
        return src  # one row per corner in order, as exploder writes `vt`/`vn`
    return array("f", (src[i * width + k] for i in idx for k in range(width)))


def _split_faces(flines: list[bytes]) -> tuple[list[int], list[list[bytes]]]:
    """Corner counts per face and the corners' `v/vt/vn` fields, padded to three."""
    counts = []
    fields: list[list[bytes]] = [[], [], []]
    for line in flines:
        corners = line.split()[1:]
        counts.append(len(corners))
        for c in corners:
            parts = c.split(b"/")
            for k in range(3):
                fields[k].append(parts[k] if k < len(parts) and parts[k] else b"0")
    return counts, fields


def _ints(tokens: list[bytes]) -> Any:
    out = array("i", map(int, tokens))
    return np.frombuffer(out, dtype=np.int32).astype(np.int64) if np is not None else out


def _faces_fast(flines: list[bytes]) -> tuple[Any, list[Any]] | None:
    """Triangles all written alike (`f a/b/c` ×3, as exploder writes them), parsed in
    bulk; None when the faces are not that regular."""
    if not flines:
        return None
    first = flines[0].split()[1:]
    if len(first) != 3:
        return None
    width = first[0].count(b"/") + 1
    joined = b" ".join(line[2:] for line in flines)
    tokens = joined.replace(b"//", b"/0/").replace(b"/", b" ").split()
    if len(tokens) != len(flines) * 3 * width:
        return None
    table = _ints(tokens)
    if np is not None:
        table = table.reshape(-1, width)
        fields = [table[:, k] if k < width else np.zeros(len(table), np.int64) for k in range(3)]
        return np.full(len(flines), 3, np.int32), fields
    zeros = array("i", [0]) * (len(table) // width)
    fields = [table[k::width] if k < width else zeros for k in range(3)]
    return array("i", [3]) * len(flines), fields


def read_obj(path: str) -> ObjMesh:
    """Reads `path`: vertices in file order, faces, `vt`/`vn` per corner, `usemtl` runs."""
    with open(path, "rb") as f:
        data = f.read()
    vs: list[bytes] = []
    vts: list[bytes] = []
    vns: list[bytes] = []
    fs: list[bytes] = []
    runs: list[tuple[int, str]] = []
    mtllibs: list[str] = []
    for line in data.splitlines():
        head = line[:3]
        if head == b"v  " or head[:2] == b"v ":
            vs.append(line[2:])
        elif head == b"vt ":
            vts.append(line[3:])
        elif head == b"vn ":
            vns.append(line[3:])
        elif head[:2] == b"f ":
            fs.append(line)
        elif line.startswith(b"usemtl"):
            runs.append((len(fs), line[6:].strip().decode("utf-8", "replace")))
        elif line.startswith(b"mtllib"):
            mtllibs.append(line[6:].strip().decode("utf-8", "replace"))
    co = _floats(vs)
    uv_src = _floats([b" ".join(v.split()[:2]) for v in vts]) if vts else None
    n_src = _floats(vns) if vns else None
    fast = _faces_fast(fs)
    if fast is not None:
        counts, (fv, ft, fn) = fast
    else:
        counts, raw = _split_faces(fs)
        fv, ft, fn = (_ints(r) for r in raw)
    loops = _resolve(fv, len(vs))
    has_uv = uv_src is not None and all(ft[i] != 0 for i in range(min(1, len(ft))))
    has_n = n_src is not None and all(fn[i] != 0 for i in range(min(1, len(fn))))
    uv = _gather(uv_src, _resolve(ft, len(vts)), 2) if has_uv else None
    normal = _gather(n_src, _resolve(fn, len(vns)), 3) if has_n else None
    names: list[str] = []
    face_material = _face_materials(runs, len(fs), names)
    if np is not None:
        total = np.asarray(counts, dtype=np.int32)
        start = np.concatenate(([0], np.cumsum(total)[:-1])).astype(np.int32)
    else:
        total = array("i", counts)
        start = array("i", [0] * len(counts))
        for i in range(1, len(counts)):
            start[i] = start[i - 1] + counts[i - 1]
    return ObjMesh(co, loops, start, total, uv, normal, face_material, names, mtllibs)


def _face_materials(runs: list[tuple[int, str]], faces: int, names: list[str]) -> Any:
    """The material slot of each face from the `usemtl` runs (slot order = first use)."""
    slots = array("i", [0]) * faces
    for k, (begin, name) in enumerate(runs):
        end = runs[k + 1][0] if k + 1 < len(runs) else faces
        if name not in names:
            names.append(name)
        slot = names.index(name)
        if slot and end > begin:
            slots[begin:end] = array("i", [slot]) * (end - begin)
    return np.frombuffer(slots, dtype=np.int32).copy() if np is not None else slots


def read_mtl(path: str) -> dict[str, Material]:
    """The materials of an MTL file; `map_Kd` resolved against the file's folder."""
    out: dict[str, Material] = {}
    cur: Material | None = None
    folder = os.path.dirname(path)
    with open(path, encoding="utf-8", errors="replace") as f:
        for raw in f:
            parts = raw.split()
            if not parts:
                continue
            key, rest = parts[0], parts[1:]
            if key == "newmtl" and rest:
                cur = out.setdefault(" ".join(rest), Material(" ".join(rest)))
            elif cur is None:
                continue
            elif key == "Kd" and len(rest) >= 3:
                cur.color = (float(rest[0]), float(rest[1]), float(rest[2]))
            elif key == "d" and rest:
                cur.alpha = float(rest[0])
            elif key == "map_Kd" and rest:
                # Options such as `-s 1 1 1` come before the file name, which is last.
                cur.texture = os.path.join(folder, rest[-1])
    return out


SLOT = "slot_"  # material `slot_K` = the source object's material slot K


def write_obj(
    path: str, co: Any, tris: Any, uv: Any | None = None, slots: Any | None = None
) -> None:
    """Writes triangles: `co` flat xyz, `tris` flat 0-based vertex indices (3 per
    triangle), `uv` flat (2 per corner) or None, `slots` the material slot of each
    triangle or None (then `PATH.mtl` names them `slot_K`). Plain Python: the meshes
    the panel exports are small, and Debian's Blender has no numpy."""
    mtl = os.path.splitext(path)[0] + ".mtl"
    with open(path, "w", encoding="utf-8") as f:
        f.write("# written by the Exploder Blender add-on\n")
        if slots is not None:
            f.write(f"mtllib {os.path.basename(mtl)}\n")
        f.write("o mesh\n")
        f.writelines(
            f"v {co[i]:.9g} {co[i + 1]:.9g} {co[i + 2]:.9g}\n" for i in range(0, len(co), 3)
        )
        if uv is not None:
            f.writelines(f"vt {uv[i]:.9g} {uv[i + 1]:.9g}\n" for i in range(0, len(uv), 2))
        current = None
        for t in range(len(tris) // 3):
            if slots is not None and slots[t] != current:
                current = slots[t]
                f.write(f"usemtl {SLOT}{current}\n")
            a, b, c = tris[3 * t] + 1, tris[3 * t + 1] + 1, tris[3 * t + 2] + 1
            if uv is None:
                f.write(f"f {a} {b} {c}\n")
            else:
                f.write(f"f {a}/{3 * t + 1} {b}/{3 * t + 2} {c}/{3 * t + 3}\n")
    if slots is not None:
        with open(mtl, "w", encoding="utf-8") as f:
            f.writelines(f"newmtl {SLOT}{k}\nKd 0.8 0.8 0.8\n\n" for k in sorted(set(slots)))
