#!/usr/bin/env bash
# Issue 25's export figures: 1M rigid fragments (the debris scene at subdivision 17:
# 3674 × 289 = 1 061 786) × 60 frames. `simulate` of the same time span, `export` to each
# format given, and `dd` writing the PC2's byte count to the same disk (both sync at the
# end), each under /usr/bin/time for wall time and peak RSS. Results go to
# docs/performance.md by hand.
#   scripts/export_bench.sh [WORK_DIR] [FORMAT...]   (default: pc2; needs target/release/exploder)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
work="${1:-$root/target/export-bench}"
shift || true
formats=("${@:-pc2}")
bin="$root/target/release/exploder"
engine="${ENGINE:-cpu}"
mkdir -p "$work"
sed -e 's|^path = .*|path = "'"$root"'/assets/bunny.obj"|' \
    -e 's|^subdivision = .*|subdivision = 17|' \
    "$root/assets/scenes/debris.toml" >"$work/debris17.toml"
measure() { # measure NAME CMD...: wall seconds and peak RSS of CMD.
    local name="$1"; shift
    /usr/bin/time -f "result: $name: wall %e s, peak RSS %M KiB" "$@" >"$work/$name.out" 2>"$work/$name.err" \
        || { cat "$work/$name.err"; exit 1; }
    grep '^result:' "$work/$name.err"
}
# 60 frames are 0 ..= 59, t = 59 / 60 s at the scene's 60 fps.
measure simulate "$bin" simulate "$work/debris17.toml" --until 0.98333333 --engine "$engine"
for f in "${formats[@]}"; do
    measure "export-$f" "$bin" export "$work/debris17.toml" -o "$work/debris17.$f" \
        --frames 60 --engine "$engine" --overwrite
    grep -E 'size|wall time' "$work/export-$f.out" | sed "s/^/  $f: /"
    echo "  $f: $(stat -c %s "$work/debris17.$f") bytes"
done
if [ -f "$work/debris17.pc2" ]; then
    bytes=$(stat -c %s "$work/debris17.pc2")
    measure dd dd if=/dev/zero of="$work/dd.bin" bs=1M count=$(( (bytes + 1048575) / 1048576 )) conv=fdatasync
    rm -f "$work/dd.bin"
fi
