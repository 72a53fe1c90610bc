#!/usr/bin/env python3
"""Puts PNG images side by side: strip.py OUT.png IN.png [IN.png ...] (needs Pillow)."""

import sys

from PIL import Image


def main(out: str, inputs: list[str]) -> None:
    images = [Image.open(p).convert("RGB") for p in inputs]
    strip = Image.new("RGB", (sum(i.width for i in images), max(i.height for i in images)))
    x = 0
    for image in images:
        strip.paste(image, (x, 0))
        x += image.width
    strip.save(out, optimize=True)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit("usage: strip.py OUT.png IN.png [IN.png ...]")
    main(sys.argv[1], sys.argv[2:])
