#!/usr/bin/env bash
# The checks to run when a real GPU machine is lent (one prepared script, so its
# numbers come from one run on one machine): the parity tests on the real adapter,
# `exploder bench` at 4M fragments (paper and rigid), the collider scene's
# `bench --scene` (CPU and GPU wall time, BVH nodes per fragment-test on both), and the
# CPU collider pass example. Writes everything to $OUT (default ./device-out).
#
#   scripts/device_check.sh
set -u
out="${OUT:-device-out}"
mkdir -p "$out"
log() { echo "== $*" | tee -a "$out/summary.txt"; }
run() {
    local name=$1
    shift
    log "$name: $*"
    (time "$@") >"$out/$name.txt" 2>&1
    echo "rc=$?" >>"$out/$name.txt"
    tail -n 25 "$out/$name.txt" | tee -a "$out/summary.txt"
}
nvidia-smi >"$out/nvidia-smi.txt" 2>&1 || true
run build cargo build --release --locked -p exploder -p exploder-sim --examples
run parity cargo test --release --locked -p exploder-tests --test parity --test rigid_parity --test collider_parity --test gpu_oracles
bin=target/release/exploder
run bench-paper "$bin" bench --fragments 4000000 --json
run bench-rigid "$bin" bench --fragments 4000000 --physics rigid --json
run bench-ball "$bin" bench --scene assets/scenes/ball_collision.toml --json
run bench-collider "$bin" bench --scene assets/scenes/collider.toml --json
run collider-pass cargo run --release --locked -p exploder-sim --example collider_pass
log done
