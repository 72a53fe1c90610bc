#!/usr/bin/env bash
# Renders assets/scenes/collider.toml (the rock thrown through the bunny) at t = 0,
# 0.25, 0.5 and 1.5 s, 480x270, each frame labelled with its time, and puts them side by
# side in docs/collider_frames.png.
#   scripts/collider_frames.sh [EXPLODER_BINARY]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
exploder="${1:-$root/target/release/exploder}"
out="$(mktemp -d)"
# --fps 4: frames at 0, 0.25, ..., 1.5 s; frame k is t = k / 4 s.
"$exploder" render "$root/assets/scenes/collider.toml" -o "$out/frames" \
  --fps 4 --duration 1.5 --size 480x270
labelled=()
for k in 0 1 2 6; do
  t="$(awk "BEGIN { print $k / 4 }")"
  convert "$out/frames/frame_0000$k.png" -fill white -pointsize 20 -gravity northwest \
    -annotate +10+8 "t = $t s" "$out/t$k.png"
  labelled+=("$out/t$k.png")
done
convert "${labelled[@]}" +append "$root/docs/collider_frames.png"
rm -r "$out"
echo "wrote docs/collider_frames.png"
