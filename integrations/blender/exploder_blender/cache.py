"""PC2 and MDD headers, read as Blender's Mesh Cache modifier reads them
(`MOD_meshcache_pc2.cc`, `MOD_meshcache_mdd.cc`). No bpy here."""

from __future__ import annotations

import os
import struct
from dataclasses import dataclass


class CacheError(Exception):
    """A cache file that cannot be used, with a message for the user."""


@dataclass
class CacheInfo:
    """What the import needs from a cache's header.

    `fps` is None when the file does not say (PC2 stores no rate; MDD with one frame).
    """

    format: str  # "PC2" or "MDD", the modifier's `cache_format`
    points: int
    frames: int
    start_frame: int
    fps: float | None


def read_header(path: str) -> CacheInfo:
    """The header of the `.pc2` or `.mdd` at `path` (by extension)."""
    ext = os.path.splitext(path)[1].lower()
    try:
        with open(path, "rb") as f:
            if ext == ".pc2":
                return _pc2(path, f.read(32), os.fstat(f.fileno()).st_size)
            if ext == ".mdd":
                head = f.read(8)
                if len(head) < 8:
                    raise CacheError(f"{path}: too short for an MDD header")
                frames, points = struct.unpack(">ii", head)
                if frames <= 0 or points <= 0:
                    raise CacheError(f"{path}: MDD header has {frames} frames, {points} points")
                times = struct.unpack(f">{min(frames, 2)}f", f.read(4 * min(frames, 2)))
                size = os.fstat(f.fileno()).st_size
        if ext != ".mdd":
            raise CacheError(f"{path}: not a .pc2 or .mdd file")
    except OSError as e:
        raise CacheError(f"{path}: {e.strerror or e}") from e
    except struct.error as e:
        raise CacheError(f"{path}: truncated MDD header") from e
    want = 8 + 4 * frames + 12 * points * frames
    if size < want:
        raise CacheError(f"{path}: {size} bytes, but {frames} frames of {points} need {want}")
    fps = None
    if frames >= 2 and times[1] > times[0]:
        # The times are f32 of k / fps: round away the float error.
        fps = round(1.0 / (times[1] - times[0]), 3)
    start = round(times[0] * fps) if fps else 0
    return CacheInfo("MDD", points, frames, start, fps)


def _pc2(path: str, head: bytes, size: int) -> CacheInfo:
    if len(head) < 32 or head[:12] != b"POINTCACHE2\0":
        raise CacheError(f"{path}: not a PC2 file (no POINTCACHE2 header)")
    _version, points, start, _rate, frames = struct.unpack("<iiffi", head[12:32])
    if points <= 0 or frames <= 0:
        raise CacheError(f"{path}: PC2 header has {frames} samples, {points} points")
    want = 32 + 12 * points * frames
    if size < want:
        raise CacheError(f"{path}: {size} bytes, but {frames} samples of {points} need {want}")
    return CacheInfo("PC2", points, frames, round(start), None)
