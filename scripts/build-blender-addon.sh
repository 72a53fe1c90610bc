#!/usr/bin/env bash
# Builds the Blender add-on zip, target/exploder_blender.zip (or the path given), from
# integrations/blender/exploder_blender/: Preferences > Add-ons > Install takes it as is.
#   scripts/build-blender-addon.sh [OUT.zip]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="${1:-$root/target/exploder_blender.zip}"
mkdir -p "$(dirname "$out")"
# Python's zipfile, not zip(1): always there where Blender is. The package folder is the
# zip's one top-level entry, as Blender's installer expects; no __pycache__.
python3 - "$root/integrations/blender/exploder_blender" "$out" <<'PY'
import os, sys, zipfile
src, out = sys.argv[1], sys.argv[2]
tmp = out + ".tmp"
with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
    for name in sorted(os.listdir(src)):
        if name.endswith(".py"):
            z.write(os.path.join(src, name), f"exploder_blender/{name}")
os.replace(tmp, out)
print(out)
PY
