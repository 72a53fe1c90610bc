#!/usr/bin/env bash
# Makes docs/web_viewer.png, the README's picture of the page: the site of
# scripts/build-web.sh served locally, two_bombs at t = 0.5 s in headless Chromium on
# SwiftShader WebGPU (tests/web/drive.mjs; run `npm ci` in tests/web first).
set -euo pipefail
cd "$(dirname "$0")/.."
[[ -f target/web/index.html ]] || scripts/build-web.sh
port=8791
python3 -m http.server -d target/web "$port" > /dev/null 2>&1 &
server=$!
trap 'kill $server' EXIT
sleep 1
plan=$(mktemp)
cat > "$plan" <<JSON
{"url": "http://127.0.0.1:$port/?scene=two_bombs.toml", "webgpu": true, "timeout_ms": 120000,
 "viewport": {"width": 1280, "height": 800}, "steps": [
 {"wait": "window.exploderStatus && window.exploder.viewer", "timeout_ms": 60000},
 {"eval": "window.exploder.viewer.stepTo(0.5)"},
 {"eval": "(async () => { const v = window.exploder.viewer; const n = v.framesDrawn(); v.draw(); while (v.framesDrawn() < n + 2) await new Promise(r => setTimeout(r, 50)); return true; })()"},
 {"screenshot": "$PWD/docs/web_viewer.png"}]}
JSON
node tests/web/drive.mjs "$plan" > /dev/null
rm -f "$plan"
echo "wrote docs/web_viewer.png"
