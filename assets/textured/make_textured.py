#!/usr/bin/env python3
"""Writes the textured scene's assets: checker.png (a procedural 8 x 4 checker), and
sphere.obj + sphere.mtl (a UV sphere with texture coordinates and normals whose material
maps the checker). Standard library only; the output is deterministic.

    python3 assets/textured/make_textured.py   # from anywhere: writes beside this file
"""
import math
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
# The two checker colours (sRGB). Tests look for both in the rendered frame.
ORANGE = (230, 110, 30)
BLUE = (30, 90, 210)
WIDTH, HEIGHT, CHECKS_U, CHECKS_V = 512, 256, 8, 4
SEGMENTS, RINGS = 48, 24


def png(path, width, height, pixel):
    """An 8-bit RGB PNG of pixel(x, y) -> (r, g, b)."""
    rows = b"".join(
        b"\0" + bytes(c for x in range(width) for c in pixel(x, y)) for y in range(height)
    )

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body))

    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header))
        f.write(chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b""))


def checker(x, y):
    cu, cv = x * CHECKS_U // WIDTH, y * CHECKS_V // HEIGHT
    return ORANGE if (cu + cv) % 2 == 0 else BLUE


def sphere(path):
    """Rings from the north pole (+y) down; vt v = 1 at the top (OBJ convention)."""
    out = ["# UV sphere written by make_textured.py", "mtllib sphere.mtl", "o sphere"]
    for r in range(RINGS + 1):
        theta = math.pi * r / RINGS
        for s in range(SEGMENTS):
            phi = 2 * math.pi * s / SEGMENTS
            x, y, z = math.sin(theta) * math.cos(phi), math.cos(theta), math.sin(theta) * math.sin(phi)
            out.append(f"v {x:.6f} {y:.6f} {z:.6f}")
            out.append(f"vn {x:.6f} {y:.6f} {z:.6f}")
    for r in range(RINGS + 1):
        for s in range(SEGMENTS + 1):  # one extra column: the seam at u = 1
            out.append(f"vt {s / SEGMENTS:.6f} {1 - r / RINGS:.6f}")
    out.append("usemtl checker")

    def corner(r, s):
        v = r * SEGMENTS + s % SEGMENTS + 1
        t = r * (SEGMENTS + 1) + s + 1
        return f"{v}/{t}/{v}"

    for r in range(RINGS):
        for s in range(SEGMENTS):
            a, b, c, d = corner(r, s), corner(r, s + 1), corner(r + 1, s + 1), corner(r + 1, s)
            # Counter-clockwise seen from outside.
            if r > 0:
                out.append(f"f {a} {b} {c}")
            if r < RINGS - 1:
                out.append(f"f {a} {c} {d}")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


def main():
    png(os.path.join(HERE, "checker.png"), WIDTH, HEIGHT, checker)
    sphere(os.path.join(HERE, "sphere.obj"))
    with open(os.path.join(HERE, "sphere.mtl"), "w") as f:
        f.write("# written by make_textured.py\nnewmtl checker\nKd 1 1 1\nmap_Kd checker.png\n")


if __name__ == "__main__":
    main()
