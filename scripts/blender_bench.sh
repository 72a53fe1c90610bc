#!/usr/bin/env bash
# Issue 25's Blender figures: the add-on's import of a rigid-debris point cache at about
# 100k fragments (the textured sphere at subdivision 7: 2208 × 49 = 108 192 fragments,
# 61 frames), its frame changes, and a glTF import of the same scene for comparison, on
# Debian's Blender and on the bpy wheel. Results go to docs/performance.md by hand.
#   scripts/blender_bench.sh [WORK_DIR]     (needs target/release/exploder)
# EXPLODER_BPY_PYTHON names the bpy venv's python; GLTF_TIMEOUT (s, default 300) caps
# each glTF import, which Blender may not finish at this size.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
work="${1:-$root/target/blender-bench}"
bin="$root/target/release/exploder"
mkdir -p "$work"
sed -e 's|^path = .*|path = "'"$root"'/assets/textured/sphere.obj"|' \
    -e 's|^subdivision = .*|subdivision = 7|' \
    "$root/assets/scenes/textured.toml" >"$work/sphere7.toml"
"$bin" export "$work/sphere7.toml" -o "$work/sphere7.pc2" --frames 61 --engine cpu --overwrite
"$bin" export "$work/sphere7.toml" -o "$work/sphere7.glb" --frames 61 --thickness 0 \
    --engine cpu --overwrite
zip="$work/exploder_blender.zip"
"$root/scripts/build-blender-addon.sh" "$zip" >/dev/null
bench="$root/integrations/blender/bench/bench_import.py"
run() { # run NAME CMD...: the cache import, then the glTF import under a timeout.
    local name="$1"; shift
    echo "== $name"
    "$@" -- --zip "$zip" --cache "$work/sphere7.pc2" 2>&1 | grep '^result:'
    timeout "${GLTF_TIMEOUT:-300}" "$@" -- --zip "$zip" --cache "$work/sphere7.pc2" \
        --glb "$work/sphere7.glb" --changes 1 2>&1 | grep '^result: .*glTF' \
        || echo "result: $name: glTF import: not finished in ${GLTF_TIMEOUT:-300} s"
}
run "Blender $(blender -b --version 2>/dev/null | head -1)" \
    blender -b --factory-startup --python "$bench"
py="${EXPLODER_BPY_PYTHON:-${XDG_CACHE_HOME:-$HOME/.cache}/exploder-bpy-venv/bin/python}"
run "bpy wheel" "$py" "$bench"
