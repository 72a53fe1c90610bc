#!/usr/bin/env bash
# The viewer in headless Chromium, its GPU engine (SwiftShader WebGPU) beside its CPU
# engine (wasm, one thread) on two_bombs (58 784 fragments, 181 frames): the time to
# simulate from frame 0 to the end (`stepTo(3)`, until `positions()` has read the state
# back), to seek back to 1 s (from a keyframe), and the frames reached in 5 s of playing
# by the viewer's own clock. Needs the site of scripts/build-web.sh and `npm ci` in
# tests/web. Prints one line per engine.
set -euo pipefail
cd "$(dirname "$0")/.."
[[ -f target/web/index.html ]] || scripts/build-web.sh
port=8792
python3 -m http.server -d target/web "$port" > /dev/null 2>&1 &
server=$!
trap 'kill $server; rm -f "$report"' EXIT
sleep 1
timed='(async () => { const v = window.exploder.viewer; const t0 = performance.now();
  v.stepTo(@T@); await v.positions(); return performance.now() - t0; })()'
report=$(mktemp)
cat > "$report" <<'PY'
import json, sys
r = json.load(sys.stdin)
if not r["ok"]:
    sys.exit(f"failed at step {r.get('failed_step')}: {r.get('error')} {r.get('console_errors')}")
s = [x.get("value") for x in r["steps"]]
print(f"{s[1]}: frames 1 to 180 in {s[3] / 1000:.2f} s ({179 / (s[3] / 1000):.1f} frames/s), "
      f"seek back to 1 s {s[4] / 1000:.2f} s, playing 5 s reached frame {s[6]}")
PY
for engine in gpu cpu; do
  plan=$(mktemp)
  cat > "$plan" <<JSON
{"url": "http://127.0.0.1:$port/?scene=two_bombs.toml&engine=$engine", "webgpu": true,
 "timeout_ms": 600000, "viewport": {"width": 1280, "height": 800}, "steps": [
 {"wait": "window.exploderStatus && window.exploder.viewer", "timeout_ms": 60000},
 {"eval": "window.exploder.viewer.describe()"},
 {"eval": "${timed//@T@/0.02}"},
 {"eval": "${timed//@T@/3}"},
 {"eval": "${timed//@T@/1}"},
 {"eval": "window.exploder.viewer.stepTo(0)"},
 {"eval": "(async () => { const v = window.exploder.viewer; v.setPlaying(true);
   await new Promise(r => setTimeout(r, 5000)); return v.setPlaying(false); })()"}]}
JSON
  # JSON strings cannot hold raw newlines: fold the plan onto one line.
  tr '\n' ' ' < "$plan" > "$plan.json"
  node tests/web/drive.mjs "$plan.json" | python3 "$report"
  rm -f "$plan" "$plan.json"
done
