#!/usr/bin/env bash
# The demo against its --brute-force baseline along the flythrough, in one run on the
# same machine: frame times, triangles, draw calls, memory, triangles per covered
# pixel, GL errors and the PSNR of the demo's frames against the baseline's; then
# both again with --pass-timer, for each pass's time. First the preprocessing of the
# scene (time and peak memory) into a fresh cache.
#
#   tests/bench/parthenon/parthenon_vs_brute_force.sh [BUILD_DIR] [FRAMES] [SIZE] [TRIANGLES] [DEMO OPTIONS...]
#
# BUILD_DIR must be configured with -DICTINUS_BUILD_BENCHMARKS=ON and built
# (targets parthenon_demo compare_runs). On llvmpipe compare the ratios, not the
# absolute times. The scene cache is ICTINUS_BENCH_CACHE (default: a temporary folder,
# so the preprocessing is measured; set it to reuse a prepared scene).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)"
build="${1:-$root/build/release}"
frames="${2:-24}"
size="${3:-960x540}"
triangles="${4:-15000000}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
cache="${ICTINUS_BENCH_CACHE:-$out/cache}"
demo="$build/bin/parthenon_demo"

# 1. Preprocessing (skipped when the cache already holds the scene): time and peak memory.
/usr/bin/time -f "preprocess + 1 frame: %e s wall, peak resident %M KB" \
  "$demo" --headless --triangles "$triangles" --cache "$cache" --frames 1 --size 64x36 "${@:5}" 2>&1 | grep -v '\[' || true

# 2. The flythrough at one time of day, both ways, the same frames.
# --settle: the demo's buffers are resident before each frame (not timed), as when the
# path is flown at an interactive frame rate rather than in $frames jumps.
common=(--headless --triangles "$triangles" --cache "$cache" --size "$size" --frames "$frames" --time-of-day 10:00
  --settle "${@:5}")
"$demo" "${common[@]}" --brute-force --capture "$out/brute/" --stats "$out/brute.json" 2>/dev/null
"$demo" "${common[@]}" --capture "$out/demo/" --stats "$out/demo.json" 2>/dev/null
echo "parthenon: $triangles triangles, $size, $frames frames along the flythrough (A: --brute-force, B: the demo)"
"$build/bin/compare_runs" "$out/brute.json" "$out/brute" "$out/demo.json" "$out/demo"

# 3. Where the time goes: both again with --pass-timer (each pass's GPU time; it waits
# for the GPU at each frame's end, so these frame times are not the ones above).
"$demo" "${common[@]}" --brute-force --pass-timer --capture "$out/brute_passes/" --stats "$out/brute_passes.json" 2>/dev/null
"$demo" "${common[@]}" --pass-timer --capture "$out/demo_passes/" --stats "$out/demo_passes.json" 2>/dev/null
echo
echo "the same with --pass-timer"
"$build/bin/compare_runs" "$out/brute_passes.json" "$out/brute_passes" "$out/demo_passes.json" "$out/demo_passes"
