#!/usr/bin/env bash
# Renders assets/scenes/two_bombs.toml (uniform n = 4) and two_bombs_adaptive.toml
# (adaptive, the same 58 784-fragment budget) at t = 1.0 s, 480x270, both with
# [render] color_by = "size" (fragment area on one ramp: the same budget gives both the
# same mean area), and puts them side by side in docs/adaptive_vs_uniform.png (uniform
# left, adaptive right).
#   scripts/adaptive_vs_uniform.sh [EXPLODER_BINARY]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
exploder="${1:-$root/target/release/exploder}"
out="$(mktemp -d)"
for scene in two_bombs two_bombs_adaptive; do
  # A copy with color_by = "size" in its [render] table and the mesh path made
  # absolute (the copy lives outside assets/scenes/).
  sed -e "s|^path = \"\.\./|path = \"$root/assets/|" \
    -e 's|^\[render\]$|[render]\ncolor_by = "size"|' \
    "$root/assets/scenes/$scene.toml" >"$out/$scene.toml"
  grep -q '^color_by = "size"$' "$out/$scene.toml"
  # --fps 4: frames at 0, 0.25, ..., 1.0 s; frame 4 is t = 1.0 s.
  "$exploder" render "$out/$scene.toml" -o "$out/$scene" \
    --fps 4 --duration 1.0 --size 480x270
done
convert "$out/two_bombs/frame_00004.png" "$out/two_bombs_adaptive/frame_00004.png" \
  +append "$root/docs/adaptive_vs_uniform.png"
rm -r "$out"
echo "wrote docs/adaptive_vs_uniform.png"
