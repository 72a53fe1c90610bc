#!/usr/bin/env bash
# Renders the README's rigid-debris pictures: docs/debris.gif (5 s at 20 fps) and
# docs/debris_frames.png (t = 0.1, 0.4, 0.7 and 4 s side by side). Needs a release build
# and Pillow (`pip install pillow`) for the strip (scripts/strip.py).
set -euo pipefail
cd "$(dirname "$0")/.."
out="${TMPDIR:-/tmp}/debris_frames"
cargo run --release -p exploder -- render assets/scenes/debris.toml -o "$out" --fps 20 \
  --duration 5 --size 480x270 --samples 4 --engine cpu --gif docs/debris.gif --overwrite
# Frames 2, 8, 14 and 80 at 20 fps are t = 0.1, 0.4, 0.7 and 4 s.
scripts/strip.py docs/debris_frames.png "$out"/frame_0000{2,8}.png "$out"/frame_000{14,80}.png
