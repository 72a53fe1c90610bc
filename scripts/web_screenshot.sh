#!/usr/bin/env bash
# Makes docs/web_viewer.png, the README's picture of the page: the site of
# scripts/build-web.sh served locally, two_bombs at t = 0.5 s in headless Chromium on
# SwiftShader WebGPU with the GPU engine (tests/web/drive.mjs; run `npm ci` in tests/web
# first).
# `scripts/web_screenshot.sh webgl2` takes the same picture without WebGPU (WebGL2: the
# renderer's vertex-buffer draw path) into docs/web_viewer_webgl2.png.
set -euo pipefail
cd "$(dirname "$0")/.."
case ${1:-webgpu} in
  webgpu) webgpu=true engine=gpu png=docs/web_viewer.png ;;
  webgl2) webgpu=false engine=auto png=docs/web_viewer_webgl2.png ;;
  *) echo "usage: $0 [webgpu|webgl2]" >&2; exit 2 ;;
esac
[[ -f target/web/index.html ]] || scripts/build-web.sh
port=8791
python3 -m http.server -d target/web "$port" > /dev/null 2>&1 &
server=$!
trap 'kill $server' EXIT
sleep 1
plan=$(mktemp)
cat > "$plan" <<JSON
{"url": "http://127.0.0.1:$port/?scene=two_bombs.toml&engine=$engine", "webgpu": $webgpu, "timeout_ms": 120000,
 "viewport": {"width": 1280, "height": 800}, "steps": [
 {"wait": "window.exploderStatus && window.exploder.viewer", "timeout_ms": 60000},
 {"eval": "window.exploder.viewer.stepTo(0.5)"},
 {"eval": "(async () => { const v = window.exploder.viewer; const n = v.framesDrawn(); v.draw(); while (v.framesDrawn() < n + 2) await new Promise(r => setTimeout(r, 50)); return true; })()"},
 {"screenshot": "$PWD/$png"}]}
JSON
node tests/web/drive.mjs "$plan" > /dev/null
rm -f "$plan"
echo "wrote $png"
