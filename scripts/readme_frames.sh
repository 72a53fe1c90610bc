#!/usr/bin/env bash
# Renders the README's pictures of issue 29's look: docs/two_bombs_frames.png and
# docs/two_bombs.gif (t = 0, 0.75, 1.25 and 2 s of the two-bombs scene, motion-blurred),
# docs/before_after.png (the debris scene at t = 0.4 s: left without shadows, thickness
# and motion blur, as before issue 29; right with the scene's own settings) and, through
# scripts/debris_pictures.sh, the debris strip and GIF. Needs a release build and Pillow (`pip install pillow`) for scripts/strip.py.
set -euo pipefail
cd "$(dirname "$0")/.."
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"; rm -f assets/scenes/.before.toml' EXIT
bin=target/release/exploder
cargo build --release -p exploder
# Two bombs at 20 frames/s, with motion blur (a half-frame shutter spans 6 of its steps):
# frames 0, 15, 25 and 40 are t = 0, 0.75, 1.25 and 2 s.
"$bin" render assets/scenes/two_bombs.toml -o "$tmp/two" --fps 20 --duration 2 \
  --size 480x270 --samples 4 --engine cpu --motion-blur 8 --gif docs/two_bombs.gif --overwrite
scripts/strip.py docs/two_bombs_frames.png "$tmp"/two/frame_000{00,15,25,40}.png
# Before and after: the same frame (8 at 20 frames/s), the scene's look switched off.
# The copy sits beside the scene so that its relative mesh path still resolves.
sed -e 's/^motion_blur_samples = .*/motion_blur_samples = 1/' -e 's/^thickness = .*/thickness = 0.0/' \
  -e 's/^\[render\]/[render]\nshadows = false/' assets/scenes/debris.toml > assets/scenes/.before.toml
for look in before after; do
  scene=assets/scenes/debris.toml
  [ "$look" = before ] && scene=assets/scenes/.before.toml
  "$bin" render "$scene" -o "$tmp/$look" --fps 20 --start-frame 8 --end-frame 8 \
    --size 640x360 --samples 4 --engine cpu --overwrite
done
scripts/strip.py docs/before_after.png "$tmp/before/frame_00008.png" "$tmp/after/frame_00008.png"
scripts/debris_pictures.sh
