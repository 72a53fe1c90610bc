#!/usr/bin/env bash
# Builds Exploder's web site into target/web/: index.html, the .wasm with its JS glue, and
# the shipped scenes and meshes. Serve it with any static file server, e.g.
#   python3 -m http.server -d target/web
# Needs the wasm target and wasm-bindgen-cli of the version in Cargo.lock (docs/web.md):
#   rustup target add wasm32-unknown-unknown
#   cargo install wasm-bindgen-cli --version <Cargo.lock's wasm-bindgen>
# Set EXPLODER_WEB_PROFILE=dev for a quicker, larger debug build.
set -euo pipefail
cd "$(dirname "$0")/.."

profile=${EXPLODER_WEB_PROFILE:-web}
out=target/web
want=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/[^0-9.]/, ""); print; exit }' Cargo.lock)
have=$(wasm-bindgen --version 2>/dev/null | awk '{ print $2 }' || true)
if [[ -z "$have" ]]; then
  echo "error: wasm-bindgen: not installed; run: cargo install wasm-bindgen-cli --version $want" >&2
  exit 1
fi
if [[ "$have" != "$want" ]]; then
  echo "error: wasm-bindgen: version $have, but Cargo.lock has $want; run: cargo install wasm-bindgen-cli --version $want" >&2
  exit 1
fi

cargo build --profile "$profile" --target wasm32-unknown-unknown -p exploder-web
dir=$profile
[[ "$profile" == dev ]] && dir=debug
wasm=${CARGO_TARGET_DIR:-target}/wasm32-unknown-unknown/$dir/exploder_web.wasm

rm -rf "$out"
mkdir -p "$out/pkg" "$out/assets"
wasm-bindgen --target web --no-typescript --out-dir "$out/pkg" "$wasm"
# binaryen's wasm-opt from npm (crates/web/tools, `npm ci` there), else one on PATH:
# -Os takes the module under the 10 MB a page should download (IEEE float semantics are
# kept: no --fast-math). Its result is cached by the input's hash: it takes minutes.
opt=crates/web/tools/node_modules/.bin/wasm-opt
command -v "$opt" > /dev/null || opt=$(command -v wasm-opt || true)
if [[ -n "$opt" ]]; then
  cache=${CARGO_TARGET_DIR:-target}/wasm-opt-cache
  mkdir -p "$cache"
  key=$cache/$(sha256sum "$out/pkg/exploder_web_bg.wasm" | cut -c1-32).wasm
  if [[ ! -f "$key" ]]; then
    "$opt" -Os --enable-bulk-memory --enable-nontrapping-float-to-int --enable-sign-ext \
      --enable-mutable-globals -o "$key.tmp" "$out/pkg/exploder_web_bg.wasm"
    mv "$key.tmp" "$key"
  fi
  cp "$key" "$out/pkg/exploder_web_bg.wasm"
else
  echo "note: no wasm-opt (npm ci --prefix crates/web/tools): the .wasm is not optimised for size" >&2
fi
cp crates/web/www/*.html crates/web/www/*.js "$out/"

# The shipped scenes and every mesh-related file under assets/, keyed relative to the
# scenes' folder as the page hands them to `exploder.load`.
cp -r assets/scenes "$out/assets/"
files=()
while IFS= read -r f; do
  mkdir -p "$out/$(dirname "$f")"
  cp "$f" "$out/$f"
  files+=("\"../${f#assets/}\"")
done < <(find assets -path assets/scenes -prune -o -type f \
  \( -name '*.obj' -o -name '*.mtl' -o -name '*.png' -o -name '*.jpg' -o -name '*.jpeg' \
     -o -name '*.gltf' -o -name '*.glb' -o -name '*.bin' \) -print | sort)
scenes=()
for s in assets/scenes/*.toml; do scenes+=("\"$(basename "$s")\""); done
join() { local IFS=,; echo "$*"; }
printf '{"scenes":[%s],"files":[%s]}\n' "$(join "${scenes[@]}")" "$(join "${files[@]}")" \
  > "$out/assets/manifest.json"

size=$(stat -c %s "$out/pkg/exploder_web_bg.wasm")
gz=$(gzip -9 -c "$out/pkg/exploder_web_bg.wasm" | wc -c)
echo "built $out: exploder_web_bg.wasm $((size / 1024)) KiB ($((gz / 1024)) KiB gzipped)"
